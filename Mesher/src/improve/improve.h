/*
 * improve.h -- mesh improvement on the smallest sine of the dihedral angles.
 *
 * The stage works in place on the kernel's tet mesh (fm_improve_tetmesh: the pipeline's
 * recovered, classified mesh, with the constraint record of recovery), or on plain
 * arrays (fm_improve, which builds a kernel mesh from them and returns new arrays). It
 * climbs hills: every change it accepts raises the worst smallest-sine quality of
 * the tets it touches, so the mesh never gets worse. It never removes or crosses a
 * constrained triangle nor moves a vertex off one; it may split one with a Steiner point
 * on it (split.c: the pieces keep its input triangle and sides, the point is recorded on
 * its input edge or triangle). It never changes the boundary or a region's volume (except
 * by peel-off, which is off unless asked for, and by the rounding of boundary points to
 * doubles), and keeps every tet positively oriented (exact orient3d).
 *
 * Quality measure: per tet the smallest sine of its six dihedral angles (negative for an
 * inverted tet). A tet is bad when its smallest dihedral angle is below bad_min_dihedral
 * or its largest above bad_max_dihedral (degrees). A bad tet is forced when a vertex of
 * it sits at a sharp input feature (forced.c): an input vertex with an input face angle
 * below bad_min_dihedral, or an input vertex or an edge point on an input edge along
 * which two input faces meet at less than bad_min_dihedral. The features are computed
 * once from the input triangles' coordinates, never from the mesh.
 */
#ifndef FM_IMPROVE_H
#define FM_IMPROVE_H

#include <math.h>
#include <stdint.h>

#include "fragmesh.h"
#include "kernel/mesh.h"

typedef struct fm_improve_input {
    int64_t num_points;
    const double *xyz;           /* 3 per point */
    const uint8_t *kind;         /* fm_point_kind per point; NULL: every point is fixed */
    /* The constraint record, as recovery made it (membership is never re-decided from
     * coordinates). owner: per point, the input edge an FM_POINT_EDGE point lies on or the
     * input triangle an FM_POINT_FACE point lies in (ignored for other kinds). The input
     * triangles' corners and the input edges' ends are FM_POINT_INPUT points (they never
     * move), so a plane or line through them is exact input geometry. NULL owner or NULL
     * triangle_input: every FACE and EDGE point is fixed.
     * A FACE point of input triangle T moves in the plane through T's corners iff every
     * wall face at it is a constrained triangle of T; an EDGE point of input edge e moves
     * along the line through e's ends iff every wall face at it is a constrained triangle
     * of an input triangle that has e as an edge; an INPUT point never moves; a
     * VOLUME/LATTICE point moves only when no wall face touches it. */
    const int64_t *owner;
    int64_t num_input_triangles;
    const int64_t *input_triangle_corners;  /* 3 per input triangle: point indices */
    int64_t num_input_edges;
    const int64_t *input_edge_ends;         /* 2 per input edge: point indices */
    /* For the forced causes (forced.c): per input triangle its three edges (of corners
     * (0,1), (1,2), (2,0); NULL: no dihedral cause) and the input face it was cut from
     * (the triangles of one face contiguous; NULL: every triangle is a face of its own). */
    const int64_t *input_triangle_edges;
    const int64_t *input_triangle_face;
    int64_t num_tets;
    const int64_t *tets;         /* 4 per tet, positively oriented */
    const int32_t *regions;      /* per tet; NULL: all in region 0 */
    int64_t num_triangles;
    const int64_t *triangles;    /* 3 per constrained triangle (any order); each must be a
                                    face of the mesh */
    const int64_t *triangle_input; /* per constrained triangle: the input triangle it is
                                      part of (see owner) */
    double bad_min_dihedral;     /* degrees (default 10) */
    double bad_max_dihedral;     /* degrees (default 165) */
    double seconds_budget;       /* <= 0: no time limit */
    int max_passes;              /* passes over the bad tets (default 20) */
    int smooth, flip, insert;    /* enable the operations (default on) */
    double smooth_worth;         /* the first round smooths the movable vertices of the tets
                                    whose smallest sine is below this (default 0.3, about
                                    17.5 degrees; > 1: every movable vertex) */
    int peel;                    /* allow sliver peel-off on the outer boundary (default
                                    off: it changes the meshed volume) */
    int polish;                  /* after the bad tets, raise the worst good tets with
                                    smoothing, flips and insertion without touching a bad
                                    tet (default on; polish.c) */
    int split;                   /* Steiner points on constrained edges and faces where
                                    the interior operations fail (default on; only in
                                    place, fm_improve_tetmesh: fm_improve's result has no
                                    constrained triangles to report them in) */
    uint64_t memory_limit;       /* bytes of the kernel mesh and the improvement's arrays
                                    beside it, as they grow; 0: none; exceeding it is
                                    FM_ERR_MEMORY_LIMIT */
    fm_progress_fn progress;     /* stage FM_STAGE_IMPROVE; may be NULL */
    void *progress_user;
} fm_improve_input;

typedef struct fm_improve_stats {
    int64_t points, tets;                    /* after */
    int64_t bad_before, bad_after;           /* all bad tets (forced included) */
    int64_t forced_before, forced_after;     /* the forced ones among them */
    int64_t bad_by_cause_after[FM_FORCED_KIND_COUNT];  /* [FM_FORCED_NONE]: unforced */
    double min_dihedral_unforced_after;      /* over the tets not forced; 180 if none */
    double min_dihedral_before, min_dihedral_after;   /* degrees, over the mesh */
    double max_dihedral_before, max_dihedral_after;
    double min_sine_before, min_sine_after;
    int64_t min_dihedral_hist_before[FM_HISTOGRAM_BINS], min_dihedral_hist_after[FM_HISTOGRAM_BINS];
    int64_t max_dihedral_hist_before[FM_HISTOGRAM_BINS], max_dihedral_hist_after[FM_HISTOGRAM_BINS];
    int64_t smoothed, flips23, flips32, flips44, peeled;  /* accepted operations */
    int64_t inserted, removed;               /* points added / swallowed by insertion */
    int64_t split_edges, split_faces;        /* Steiner points put on input edges / faces */
    int64_t movable_vertices, passes;
    int budget_exhausted;                     /* stopped by time or passes, not by convergence */
    double seconds;
} fm_improve_stats;

typedef struct fm_improve_result {
    int64_t num_points;
    double *xyz;                 /* 3 per point: the input points that remain, in input
                                    order (some moved), then the inserted points */
    uint8_t *kind;               /* their kinds; inserted points are FM_POINT_VOLUME */
    int64_t *point_map;          /* per input point: its index in xyz, -1 when removed
                                    (only free lattice/volume points are ever removed) */
    int64_t num_tets;
    int64_t *tets;               /* 4 per tet, positively oriented */
    int32_t *regions;
    uint8_t *bad;                /* per tet: 1 when bad */
    uint8_t *forced;             /* per tet: the fm_forced_kind of a bad tet, 0 if none */
    int64_t *forced_ids;         /* 2 per tet: the cause's point indices (-1: none) */
    fm_improve_stats stats;
} fm_improve_result;

/* Defaults: 10 / 165 degrees, no time limit, 20 passes, smoothing, flips and point
 * insertion on, peel off;
 * every array NULL and every count 0. */
void fm_improve_input_default(fm_improve_input *in);

/* Improves the mesh described by *in and writes fresh arrays to *out (release with
 * fm_improve_result_free; *out is zeroed first and left empty on failure). The input
 * arrays are not modified. FM_ERR_ARGUMENT for inconsistent input (a tet with an index out
 * of range, a negatively oriented tet, a face shared by more than two tets, a constrained
 * triangle that is not a mesh face), FM_ERR_MEMORY, FM_ERR_MEMORY_LIMIT, FM_ERR_ABORTED when the progress
 * callback asks to stop. */
fm_status fm_improve(const fm_improve_input *in, fm_improve_result *out, fm_error *error);
void fm_improve_result_free(fm_improve_result *out);

/* In place on a kernel mesh (the pipeline's recovered, classified mesh): region holds one
 * region per slot, -1 outside (exterior tets; infinite tets are set to -1); no tet of
 * region -1 is relabelled or re-triangulated, except combinatorially around a Steiner
 * point put on the outer boundary (split.c); a face towards one is a wall;
 * a boundary vertex may slide within its input face, so the orientation of the region -1
 * tets at it is not kept (the result leaves them out). Of *in the options, the kinds
 * (per vertex of mesh), the record and the constrained triangles are used (xyz, tets,
 * regions and the counts of points and tets are ignored; the mesh's adjacency and
 * orientation are trusted). The mesh keeps its vertex numbering: inserted points are
 * appended, swallowed ones stay as unused vertices marked in out->removed; *region may be
 * reallocated (it is valid on return, also on failure) and covers every slot.
 * out->forced is per slot; the causes' ids are listed for the forced slots only (few), in
 * slot order. The vertex hints of the mesh are rebuilt. */
typedef struct fm_improve_tetmesh_result {
    uint8_t *kind;               /* per vertex after: inserted points FM_POINT_VOLUME, those
                                    put on the constraints FM_POINT_EDGE / FM_POINT_FACE */
    uint8_t *removed;            /* per vertex: 1 when point insertion swallowed it */
    uint8_t *forced;             /* per slot: the fm_forced_kind of a bad tet, 0 if none */
    int64_t num_forced;          /* slots with forced != 0 */
    int64_t *forced_at;          /* those slots, ascending */
    int64_t *forced_ids;         /* 2 per entry of forced_at: the cause's vertex indices */
    /* After boundary splits (NULL and 0 when none happened): the constrained triangles
     * (3 vertices each, ascending), per triangle the index in in->triangles of the one it
     * is or was split from (its input triangle and sides are that one's), and per vertex
     * its owner (input triangle of a FACE point, input edge of an EDGE point, else -1). */
    int64_t num_triangles;
    int64_t *triangles;
    int64_t *triangle_origin;
    int64_t *owner;
    fm_improve_stats stats;
} fm_improve_tetmesh_result;
fm_status fm_improve_tetmesh(fm_tetmesh *mesh, int32_t **region, const fm_improve_input *in,
                             fm_improve_tetmesh_result *out, fm_error *error);
void fm_improve_tetmesh_result_free(fm_improve_tetmesh_result *out);

/* fmin and fmax as the C library computes them on x86-64 (the first operand when it is
 * the smaller or larger, else the second; the other one when one is a NaN), inline: the
 * quality kernels take them a dozen times per tet. */
static inline double fm_fmin(double a, double b)
{
    return isnan(a) ? b : (isnan(b) ? a : (a < b ? a : b));
}
static inline double fm_fmax(double a, double b)
{
    return isnan(a) ? b : (isnan(b) ? a : (a > b ? a : b));
}

/* ---- quality of one tet (quality.c); p[i] points to the coordinates of vertex i ---- */
/* The six dihedral angles in degrees, at edges (0,1) (0,2) (0,3) (1,2) (1,3) (2,3).
 * Returns 0 when the tet is degenerate in floating point (angles then set to 0). */
int fm_tet_dihedral_angles(const double *const p[4], double angles[6]);
/* The smallest sine of the six dihedral angles; negative when the tet is inverted. */
double fm_tet_min_sine(const double *const p[4]);
/* Smallest and largest dihedral angle in degrees. */
void fm_tet_dihedral_range(const double *const p[4], double *min_deg, double *max_deg);
/* Both at once: the range into *min_deg, *max_deg, and the smallest sine returned. */
double fm_tet_quality_range(const double *const p[4], double *min_deg, double *max_deg);
/* Everything the statistics and the schedule's screening take of one tet, from one
 * evaluation: min_sine equals fm_tet_min_sine, range_sine and the degrees
 * fm_tet_quality_range, bad_cos fm_tet_is_bad_cos with these cosines (bit for bit: the
 * same arithmetic in the same order). */
typedef struct fm_tet_measures {
    double min_sine, range_sine, min_deg, max_deg;
    int bad_cos;
} fm_tet_measures;
void fm_tet_measure(const double *const p[4], double cos_min, double cos_max,
                    fm_tet_measures *out);
/* Adds tet quality to 10-degree histograms (FM_HISTOGRAM_BINS bins, either may be NULL). */
void fm_dihedral_histogram_add(double min_deg, double max_deg, int64_t *min_hist,
                               int64_t *max_hist);
/* The same decision without angles: for a tet of positive volume (in floating point) an
 * angle is below bad_min exactly when its cosine is above cos(bad_min), so this compares
 * cosines with cos_min = cos(bad_min), cos_max = cos(bad_max). A tet of zero or negative
 * volume is bad. */
int fm_tet_is_bad_cos(const double *const p[4], double cos_min, double cos_max);
/* Whether a tet with this dihedral range is bad for the thresholds. */
int fm_dihedral_is_bad(double min_deg, double max_deg, double bad_min, double bad_max);

#endif
