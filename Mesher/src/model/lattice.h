/*
 * lattice.h -- auxiliary (Steiner) lattice points of a fragment model (private).
 *
 * The lattice fills the model's bounding box with well-spaced candidate points, then
 * keeps only those that
 *   - are at least the guard threshold away from every input triangle (an octree over
 *     the triangles finds the few near each candidate), so that no lattice point makes
 *     a sliver against a constrained face, and
 *   - lie inside some region (a ray from the point to beyond the bounding box, tested
 *     against the triangles with exact segment-triangle predicates).
 *
 * Every point is origin + unit * (I, J, K) for integers I, J, K (hexagonal: offset by
 * at most FM_LATTICE_JITTER x the spacing per axis, by a hash of (I, J, K), see jitter in
 * lattice_internal.h, so that no four points are coplanar and no five cospherical but by
 * accident), where origin is the centre of the model's bounding box and
 *   cubic:      unit = h, every (I, J, K);
 *   hexagonal:  body-centred cubic (bcc) of cube edge a = 2^(1/3) h, i.e. one point per
 *               h^3 as the cubic lattice: unit = a / 2 and I, J, K all even (cube
 *               corners) or all odd (cube centres). Its Delaunay tets are congruent
 *               (edges 0.87 a and a, dihedral angles 60 and 90 degrees) and no five of
 *               its points are cospherical, unlike the cubic and close-packed lattices;
 *   adaptive:   the same bcc pattern in the leaves of a 2:1-graded octree: the corners
 *               and centres of every leaf; unit = 2^(1/3) floor / 2. A leaf has edge
 *               2^(1/3) s for its local spacing s = floor x 2^k.
 *
 * The spacing rule (h: the spacing of cubic/hexagonal; floor: the adaptive lattice's
 * smallest spacing):
 *   - spacing > 0: h = floor = spacing; else relative_spacing > 0: h = floor =
 *     relative_spacing x diagonal; else (automatic) h = max(f, median input edge
 *     length), the input edge length of a triangle being the mean of its three edges, and
 *     f = FM_LATTICE_FLOOR_RELATIVE x diagonal; the adaptive floor is the median divided
 *     by the largest power of two that keeps it >= f (f when the median is below f), so
 *     that the median is on a level floor x 2^k: the triangles of a model of about one
 *     size then all get leaves of their size, rather than of the level the diagonal
 *     happens to put below it (measured, compsolid: 14,126 tets without, 5,299 with).
 *   - adaptive: near a triangle t the spacing is target(t) = clamp(edge length of t,
 *     floor, coarse); every leaf that meets t (its plane and bounding box) is split while
 *     its spacing exceeds FM_LATTICE_LEVEL_ROUND x target(t) (so the leaf spacing is
 *     target(t) rounded to the nearest power-of-two level: in (0.71, 1.41] x target, or
 *     the floor), and every leaf meeting the bounding box while its spacing exceeds
 *     coarse. coarse = max(floor, lattice_coarse) when given, else max(floor,
 *     FM_LATTICE_COARSE_RELATIVE x diagonal, median input edge length): a model of a few
 *     large triangles then gets about as few points inside as from the uniform lattices
 *     (measured, Data/cube.vtp, 12 triangles: 2,044 tets without the median, 52 with;
 *     hexagonal 10). Then the tree is 2:1 balanced over all 26
 *     neighbours, so the spacing grows by at most 2:1 per level away from the surfaces.
 *     The floor keeps a very finely triangulated surface from exploding the count (at
 *     most ~ area / floor^2 leaves along it); above it the count near the surfaces is
 *     proportional to the number of input triangles.
 * The output is in lexicographic (K, J, I) order and bit-identical between runs.
 * The code is in lattice.c (the driver) and the parts listed in lattice_internal.h.
 */
#ifndef FM_LATTICE_H
#define FM_LATTICE_H

#include <stdint.h>

#include "common.h"
#include "kernel/predicates.h"
#include "model/model.h"
#include "model/sizefield.h"

/* Defaults, with the reasons:
 * - FM_LATTICE_GUARD_FACTOR: the threshold is 0.5 x the local spacing. The first layer of
 *   kept points then lies between 0.5 h and 1.5 h from a face (the lattice phase relative
 *   to the face is arbitrary), i.e. on average one spacing away, as inside the lattice;
 *   a point at 0.5 h over a face triangle of edge ~h still makes a tet whose height is
 *   ~0.6 x that of a regular one, while points much closer (0.2 h) are what makes
 *   slivers and needles against the face. Measured (bench_lattice.sh, adaptive, seven
 *   shared models): neither 0.4 nor 0.65 is better than 0.5 on all of them.
 * - FM_LATTICE_FLOOR_RELATIVE: 0.002 of the diagonal, below the shortest input edges of
 *   the shared models (0.003 to 0.006 of the diagonal, t16: 0.0003), so that it only
 *   bounds pathological inputs; 2^9 floor cells per side at most.
 * - FM_LATTICE_COARSE_RELATIVE: adaptive leaves grow to at most 0.1 of the diagonal, so
 *   that the interior of a bulky model still has a few points per direction.
 * - FM_LATTICE_LEVEL_ROUND: sqrt(2), the target rounded to the nearest level in log
 *   scale. Measured: 1 (leaf <= target) gives 1.6 to 2.9 x the lattice points for 0.03
 *   to 0.6 points less of tets below 10 degrees; 2 gives 0.2 to 0.7 x the points and up
 *   to 3.1 % of tets below 10 degrees (knot1).
 * - FM_LATTICE_JITTER: the hexagonal points' offset, 7e-3 of the spacing (less when the
 *   guard threshold is below 14 x that): far above the predicates' filter bounds, so that
 *   the lattice's own coplanar and cospherical sets leave the exact path, and far below
 *   anything the quality sees, as the bcc Delaunay tets are not degenerate (every other
 *   point is 0.34 cube edges farther from a tet's circumcentre than its corners).
 *   Measured (shared models): the exact calls beyond those of the input vertices alone
 *   fall to about none, and the share of tets below 10 degrees stays (within 0.06
 *   points); 1e-3 to 1e-2 do alike, and 7e-3 is one whose improved meshes are no worse
 *   on any model (couplingdown's count of bad tets left after the improvement moves by
 *   10 % with any change of the points). The cubic and adaptive lattices are not offset:
 *   their Delaunay tets are degenerate (cube corners, the 2:1 transitions), the exact
 *   path's symbolic perturbation splits them into good tets, and an offset splits them at
 *   random into slivers (measured with 1e-3, shared models but couplingdown, whose input
 *   alone makes 10 to 14 %: tets below 10 degrees, cubic 0.3..1.3 % become 3.8..14 %,
 *   adaptive 0.3..1.1 % become 0.9..1.8 %).
 * The spacing defaults themselves (options->spacing, relative_spacing) are in
 * fm_options_default; relative_spacing 0 selects the automatic rule above. */
#define FM_LATTICE_GUARD_FACTOR 0.5
#define FM_LATTICE_JITTER 7e-3
#define FM_LATTICE_FLOOR_RELATIVE 0.002
#define FM_LATTICE_COARSE_RELATIVE 0.1
#define FM_LATTICE_LEVEL_ROUND 1.4142135623730951
/* Refuse more candidates than this (the spacing is then far too small for the model). */
#define FM_LATTICE_MAX_CANDIDATES ((int64_t)1 << 27)

typedef struct fm_lattice_stats {
    int64_t proposed;           /* candidates inside the bounding box */
    int64_t rejected_guard;     /* closer to an input triangle than the threshold */
    int64_t rejected_exterior;  /* in no region */
    int64_t rejected_unresolved; /* every ray cast hit an edge/vertex or was too close to
                                  * call; dropped, which is always safe (0 in practice) */
    int64_t inserted;           /* returned */
    int64_t recast;             /* points whose lattice-line ray was inconclusive and that
                                 * were cast again on their own (a cost figure) */
    double seconds;             /* wall time of the whole generation */
    double spacing;             /* h (cubic, hexagonal) or the floor (adaptive) */
    double median_edge;         /* median input edge length (see the spacing rule) */
    double coarse;              /* adaptive: the largest spacing allowed */
    /* h is the spacing of equal density: one point per h^3 in every lattice */
    double threshold;           /* the guard threshold at that spacing */
    double origin[3], unit;     /* every point is origin + unit * integer vector */
    int64_t cells;              /* adaptive: leaves of the graded octree */
} fm_lattice_stats;

/* The lattice's parameters: those of fm_options (fm_lattice_params_from_options) and the
 * ones only tests and benchmarks set (keep_cells, points_only). */
typedef struct fm_lattice_params {
    fm_lattice kind;
    double spacing;          /* > 0: absolute h (the floor for adaptive) */
    double relative_spacing; /* used when spacing <= 0: h = relative_spacing x diagonal;
                              * both <= 0: automatic (see the spacing rule) */
    double coarse;           /* adaptive: largest spacing; <= 0: FM_LATTICE_COARSE_RELATIVE
                              * x diagonal */
    double guard_factor;     /* threshold = guard_factor x local spacing; <= 0: default */
    int keep_cells;          /* adaptive: return the octree leaves (tests, debugging) */
    int points_only;         /* only the coordinates: spacing and region stay NULL */
    fm_progress_fn progress; /* may be NULL; stage FM_STAGE_LATTICE */
    void *progress_user;
    uint64_t memory_limit;   /* bytes, 0: none */
} fm_lattice_params;

/* The parameters fm_options implies (kind, spacing, relative spacing, progress, memory
 * limit) with the defaults above for the rest. options may be NULL (fm_options_default). */
void fm_lattice_params_from_options(const fm_options *options, fm_lattice_params *params);

typedef struct fm_lattice_points {
    int64_t count;
    double *xyz;       /* 3 per point */
    double *spacing;   /* per point: the local spacing (its threshold is factor x this);
                        * NULL with points_only */
    int32_t *region;   /* per point: its region (labelled models) or 0 (unlabelled); NULL
                        * with points_only */
    int64_t num_cells;
    double *cells;     /* adaptive with keep_cells: 4 per leaf, low corner x y z and edge
                        * (2^(1/3) x its local spacing) */
} fm_lattice_points;

/* Generates the lattice points of model m (triangulated as tris, by fm_model_triangulate)
 * into *out (which the caller frees with fm_lattice_points_free, also after a failure),
 * and fills *stats (may be NULL). kind FM_LATTICE_NONE gives no points.
 * Requires a validated model. Every returned point is at least guard_factor x its local
 * spacing from every triangle (double point-triangle distance, see lattice.c), inside
 * the bounding box and inside some region. Deterministic.
 * Fails with FM_ERR_ARGUMENT (bad spacing, too many candidates), FM_ERR_MEMORY,
 * FM_ERR_MEMORY_LIMIT or FM_ERR_ABORTED (the progress callback asked to stop). */
fm_status fm_lattice_build(const fm_model *m, const fm_model_triangles *tris,
                           const fm_lattice_params *params, fm_predicates *pred,
                           fm_lattice_points *out, fm_lattice_stats *stats, fm_error *e);
void fm_lattice_points_free(fm_lattice_points *pts);

/* The entry point the pipeline uses: fm_lattice_build with the parameters of options
 * (fm_lattice_params_from_options); *xyz is malloc'ed (3 doubles per point, the caller
 * frees it; NULL when *count is 0). options may be NULL. field: NULL, or where the
 * lattice's local spacing is written (sizefield.h; the caller frees it with
 * fm_size_field_free, also after a failure; empty for FM_LATTICE_NONE). */
fm_status fm_lattice_generate(const fm_model *m, const fm_model_triangles *tris,
                              const fm_options *options, fm_predicates *pred, double **xyz,
                              int64_t *count, fm_lattice_stats *stats, fm_size_field *field,
                              fm_error *e);

/* Squared Euclidean distance from point p to the closed triangle abc, in double (exposed
 * for the tests, which check it against their own derivation). */
double fm_point_triangle_distance2(const double *p, const double *a, const double *b,
                                   const double *c);

#endif
