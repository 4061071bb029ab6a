/*
 * pipeline.h -- fm_mesh_build with the variants the part builds need (parts/): the
 * interface stage sizes the boundary at the lattice's spacing without inserting the
 * lattice, and a part build takes every input face as frozen.
 */
#ifndef FM_PIPELINE_H
#define FM_PIPELINE_H

#include "fragmesh.h"
#include "model/lattice.h"

typedef struct fm_build_mode {
    /* The lattice is generated for its size field only: the boundary sizing points are
     * made at its spacing and inserted, its own points are not. */
    int sizing_only;
    /* Every input face is frozen (its triangles are final): no boundary sizing, recovery
     * may put no Steiner point on an input edge or triangle (the build fails naming the
     * first one and the count), the improvement does not split the boundary. Input
     * vertices never move in any build, so the frozen triangles keep their coordinates. */
    int frozen;
    fm_lattice_stats *lattice;  /* NULL, or receives the lattice's figures */
    /* frozen: NULL, or the edges to keep the lattice away from, which also receives the
     * edges this build had to split (parts/frozen.h) */
    struct fm_frozen_protect *protect;
} fm_build_mode;

/* fm_mesh_build in the given mode (NULL: the default build, which fm_mesh_build is). */
fm_status fm_mesh_build_mode(const fm_model *model, const fm_options *options,
                             const fm_build_mode *mode, fm_mesh **out, fm_error *error);

#endif
