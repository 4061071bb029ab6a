/*
 * fragmesh.h -- the one public header of the fragmesh core.
 *
 * The core builds tetrahedral meshes: a plain Delaunay tetrahedralization of a point set
 * (fm_delaunay_*), and the constrained, region-classified mesh of a fragment model
 * (fm_model_*, fm_mesh_*). It is C11, depends on GMP and libm only, keeps no global
 * state, and is re-entrant: separate handles may be used from separate threads at once.
 *
 * Every call that can fail returns an fm_status and, when the caller passes an fm_error,
 * fills it with a message that names the offending entity (point, face, fragment,
 * region, coordinate). The library never prints, never exits and never modifies the
 * caller's arrays.
 */
#ifndef FRAGMESH_H
#define FRAGMESH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FM_VERSION_MAJOR 0
#define FM_VERSION_MINOR 1
#define FM_VERSION_PATCH 0

/* ------------------------------------------------------------------------------------
 * Status codes and errors
 * ---------------------------------------------------------------------------------- */
typedef enum fm_status {
    FM_OK = 0,
    FM_ERR_ARGUMENT = 1,           /* a NULL handle, a negative count, an unknown option */
    FM_ERR_MEMORY = 2,             /* an allocation failed */
    FM_ERR_MEMORY_LIMIT = 3,       /* the configured memory limit would be exceeded */
    FM_ERR_ABORTED = 4,            /* the progress callback asked to stop */
    FM_ERR_NONFINITE = 5,          /* a NaN or infinite coordinate */
    FM_ERR_DEGENERATE_INPUT = 6,   /* fewer than 4 distinct points, or all points coplanar */
    FM_ERR_EMPTY_MODEL = 7,        /* a model without faces */
    FM_ERR_INDEX_RANGE = 8,        /* a face refers to a vertex that does not exist */
    FM_ERR_REPEATED_VERTEX = 9,    /* a face uses one vertex twice */
    FM_ERR_ZERO_AREA = 10,         /* a face whose vertices are collinear */
    FM_ERR_NONPLANAR = 11,         /* a polygon whose vertices are not coplanar */
    FM_ERR_DUPLICATE_FACE = 12,    /* two faces with the same vertex set */
    FM_ERR_COINCIDENT_VERTICES = 13, /* two vertices with the same coordinates */
    FM_ERR_INTERSECTING_FACES = 14,  /* two faces meet other than in a shared edge/vertex, or
                                        a vertex no face uses lies on a face */
    FM_ERR_OPEN_REGION = 15,       /* a region's boundary is not closed */
    FM_ERR_CONTRADICTING_LABELS = 16, /* the sides of a region's boundary disagree */
    FM_ERR_REGION_LABEL = 17,      /* a region id out of range or a face exterior on both sides */
    FM_ERR_RECOVERY_FAILED = 18,   /* boundary recovery could not complete: a feature
                                    * below double precision or faces meeting at a very
                                    * sharp angle (the message says where), else a bug:
                                    * report it */
    FM_ERR_NOT_IMPLEMENTED = 19,   /* an option the core does not yet support */
    FM_ERR_INTERNAL = 20,          /* an internal consistency check failed (a bug: report it) */
    FM_STATUS_COUNT
} fm_status;

/* The message buffer is large enough for an entity name, coordinates and a hint. */
#define FM_ERROR_MESSAGE_SIZE 512

typedef struct fm_error {
    fm_status status;
    /* The entities involved, -1 where not applicable. */
    int64_t face;       /* input face index */
    int64_t other_face; /* the second face of a pair (duplicate, intersection) */
    int64_t vertex;     /* input vertex index */
    int64_t fragment;
    int64_t region;
    char message[FM_ERROR_MESSAGE_SIZE];
} fm_error;

/* A short, static, human-readable name of a status ("intersecting faces"). */
const char *fm_status_name(fm_status status);

/* ------------------------------------------------------------------------------------
 * Exact-predicate counters (for benchmarks)
 * ---------------------------------------------------------------------------------- */
typedef struct fm_predicate_counts {
    uint64_t orient3d_calls, orient3d_exact;  /* total calls, calls that took the GMP path */
    uint64_t insphere_calls, insphere_exact;
    uint64_t other_calls, other_exact;        /* lower-dimensional predicates */
    uint64_t perturbed;                       /* exact zeros resolved by symbolic perturbation */
} fm_predicate_counts;

/* ------------------------------------------------------------------------------------
 * Progress and abort
 * ---------------------------------------------------------------------------------- */
/* The stages of fm_mesh_build in the order they run (fm_delaunay_create reports
 * FM_STAGE_DELAUNAY only). FM_STAGE_DONE is reported once, with fraction 1, when a build
 * has succeeded. */
typedef enum fm_stage {
    FM_STAGE_VALIDATE = 0,   /* checking the model */
    FM_STAGE_LATTICE = 1,    /* auxiliary lattice points */
    FM_STAGE_DELAUNAY = 2,   /* Delaunay tetrahedralization of the points */
    FM_STAGE_EDGES = 3,      /* recovering the input edges */
    FM_STAGE_FACES = 4,      /* recovering the input faces */
    FM_STAGE_CLASSIFY = 5,   /* carving and region classification */
    FM_STAGE_IMPROVE = 6,    /* mesh improvement */
    FM_STAGE_DONE = 7,
    FM_STAGE_COUNT
} fm_stage;

/* A short, static, human-readable name of a stage ("Recovering faces"). */
const char *fm_stage_name(fm_stage stage);

/* Called between and inside stages with the stage and its progress in [0, 1] (a stage
 * may be reported again after a later one: recovery alternates edges and faces).
 * Returning non-zero asks the core to stop: the running call then frees what it built
 * and returns FM_ERR_ABORTED. */
typedef int (*fm_progress_fn)(void *user, fm_stage stage, double fraction);

/* ------------------------------------------------------------------------------------
 * Delaunay tetrahedralization of a point set
 * ---------------------------------------------------------------------------------- */
typedef struct fm_delaunay fm_delaunay;

typedef struct fm_delaunay_options {
    uint64_t seed;            /* the seed of the BRIO randomisation (deterministic) */
    fm_progress_fn progress;  /* may be NULL */
    void *progress_user;
} fm_delaunay_options;

void fm_delaunay_options_default(fm_delaunay_options *options);

/* Builds the Delaunay tetrahedralization of the n points xyz[3*i..3*i+2]. Degenerate
 * input (cospherical, coplanar subsets) gets one deterministic answer through symbolic
 * perturbation. Duplicate points are not inserted: fm_delaunay_duplicate_of tells which
 * point each one repeats. The points are copied; xyz is not kept.
 * Requires n >= 4 and at least 4 affinely independent points (FM_ERR_DEGENERATE_INPUT
 * otherwise); finite coordinates (FM_ERR_NONFINITE). options may be NULL. */
fm_status fm_delaunay_create(const double *xyz, int64_t n, const fm_delaunay_options *options,
                             fm_delaunay **out, fm_error *error);
void fm_delaunay_free(fm_delaunay *d);

int64_t fm_delaunay_num_points(const fm_delaunay *d);
int64_t fm_delaunay_num_tets(const fm_delaunay *d);
/* The number of input points that repeat another point, and for point i the index of
 * the point with the same coordinates that is a vertex of the tetrahedralization (i
 * itself when i is a vertex). Which copy becomes the vertex depends on the insertion
 * order, which is deterministic. */
int64_t fm_delaunay_num_duplicates(const fm_delaunay *d);
int64_t fm_delaunay_duplicate_of(const fm_delaunay *d, int64_t i);
/* Tet t (0 <= t < num_tets): its vertices, positively oriented (orient3d > 0, i.e.
 * (v1-v0) x (v2-v0) . (v3-v0) > 0), and its neighbours: nb[i] is the tet across the face
 * opposite vertex i, -1 on the convex hull. Either output may be NULL. */
void fm_delaunay_tet(const fm_delaunay *d, int64_t t, int32_t v[4], int64_t nb[4]);
/* Predicate counters of the run and its seconds per stage. */
void fm_delaunay_predicate_counts(const fm_delaunay *d, fm_predicate_counts *counts);
double fm_delaunay_seconds(const fm_delaunay *d);
/* The same interval in CPU time of the calling thread (what tetgen -V reports). */
double fm_delaunay_cpu_seconds(const fm_delaunay *d);

/* ------------------------------------------------------------------------------------
 * The fragment model
 * ---------------------------------------------------------------------------------- */
typedef struct fm_model fm_model;

#define FM_EXTERIOR (-1)      /* region id of the outside */
#define FM_UNLABELLED (-2)    /* region arrays absent: regions are found by flood fill */

fm_status fm_model_create(fm_model **out);
void fm_model_free(fm_model *m);
/* Appends n vertices (coordinates are copied). */
fm_status fm_model_add_vertices(fm_model *m, const double *xyz, int64_t n);
/* Appends one polygonal face with count >= 3 vertex indices (copied), in right-hand-rule
 * order: its normal points to region_positive. fragment >= 0. Regions are >= 0, or
 * FM_EXTERIOR, or FM_UNLABELLED on both sides. Indices are checked by fm_model_validate. */
fm_status fm_model_add_face(fm_model *m, const int64_t *vertices, int count, int32_t fragment,
                            int32_t region_positive, int32_t region_negative);
int64_t fm_model_num_vertices(const fm_model *m);
int64_t fm_model_num_faces(const fm_model *m);

/* Checks the model as fm_mesh_build will (index range, repeated vertices, zero-area and
 * non-planar polygons, duplicate faces, coincident vertices, intersecting faces, open
 * regions, contradicting labels, non-finite coordinates), and reports the first problem.
 * In an unlabelled model a face with a free edge (used by no other face) is dangling in
 * the region around it; one that lies outside every closed surface (the exterior on both
 * its sides) is found by fm_mesh_build's flood fill only (FM_ERR_OPEN_REGION). */
fm_status fm_model_validate(const fm_model *m, fm_error *error);

/* ------------------------------------------------------------------------------------
 * Options of the constrained mesher
 * ---------------------------------------------------------------------------------- */
typedef enum fm_lattice {
    FM_LATTICE_NONE = 0,
    FM_LATTICE_CUBIC = 1,
    FM_LATTICE_HEXAGONAL = 2,
    FM_LATTICE_ADAPTIVE = 3
} fm_lattice;

typedef struct fm_options {
    fm_lattice lattice;
    double spacing;            /* lattice spacing; <= 0: relative_spacing is used */
    double relative_spacing;   /* spacing as a fraction of the bounding-box diagonal; both
                                  <= 0: automatic (cubic, hexagonal: the median input edge
                                  length; adaptive: the local input edge length near the
                                  surfaces, floor 0.002 x the diagonal) */
    double lattice_coarse;     /* adaptive lattice: largest spacing; <= 0: 0.1 x the
                                  bounding-box diagonal, at least the median input edge
                                  length */
    double lattice_guard;      /* lattice points closer to a face than this fraction of the
                                  local spacing are not inserted; <= 0: 0.5 */
    int improve;               /* run mesh improvement (non-zero) */
    double bad_min_dihedral;   /* degrees: a tet with a smaller dihedral angle is bad */
    double bad_max_dihedral;   /* degrees: a tet with a larger dihedral angle is bad */
    double improve_seconds;    /* time budget of the improvement, <= 0: no limit */
    int improve_passes;        /* pass budget of the improvement */
    uint64_t memory_limit;     /* bytes, 0: no limit */
    uint64_t seed;             /* randomisation seed (results are deterministic per seed) */
    int threads;               /* worker threads; <= 0: the cores present. The result is
                                  bit-identical for every value */
    fm_progress_fn progress;   /* may be NULL */
    void *progress_user;
} fm_options;

void fm_options_default(fm_options *options);

/* ------------------------------------------------------------------------------------
 * The constrained, classified mesh
 * ---------------------------------------------------------------------------------- */
typedef struct fm_mesh fm_mesh;

typedef enum fm_point_kind {
    FM_POINT_INPUT = 0,        /* an input vertex */
    FM_POINT_LATTICE = 1,      /* an auxiliary lattice point */
    FM_POINT_EDGE = 2,         /* a Steiner point on an input edge (edge recovery) */
    FM_POINT_FACE = 3,         /* a Steiner point on an input face (face recovery) */
    FM_POINT_VOLUME = 4,       /* a Steiner point inside a region (recovery, improvement) */
    FM_POINT_KIND_COUNT
} fm_point_kind;

#define FM_HISTOGRAM_BINS 18   /* 10-degree bins over [0, 180] */

/* Why a bad tet of the result is forced, computed from the input alone (angles of the
 * input triangles at their corners and between the input faces along their edges), never
 * from the mesh: a bad tet is forced only when one of its vertices is an input vertex at
 * which an input face angle is below bad_min_dihedral (FM_FORCED_FACE_ANGLE), or an
 * input vertex or an FM_POINT_EDGE point on an input edge along which two input faces
 * meet at less than bad_min_dihedral on either side (FM_FORCED_DIHEDRAL). */
typedef enum fm_forced_kind {
    FM_FORCED_NONE = 0,        /* not bad, or bad with no input cause (unforced) */
    FM_FORCED_FACE_ANGLE = 1,  /* ids: the input vertex, -1 */
    FM_FORCED_DIHEDRAL = 2,    /* ids: the input edge's two input vertices, smaller first */
    FM_FORCED_KIND_COUNT
} fm_forced_kind;

typedef struct fm_statistics {
    int64_t input_vertices, input_faces, fragments, regions;
    int64_t points, tets, constrained_triangles;
    int64_t steiner[FM_POINT_KIND_COUNT];     /* points per kind */
    int64_t lattice_proposed, lattice_rejected, lattice_inserted;
    int64_t bad_before, bad_after, bad_forced;
    fm_predicate_counts predicates;
    double seconds_validate, seconds_lattice, seconds_delaunay, seconds_edges,
        seconds_faces, seconds_classify, seconds_improve, seconds_total;
    int64_t min_dihedral_before[FM_HISTOGRAM_BINS], min_dihedral_after[FM_HISTOGRAM_BINS];
    int64_t max_dihedral_before[FM_HISTOGRAM_BINS], max_dihedral_after[FM_HISTOGRAM_BINS];
    /* Input triangles recovered by local re-triangulation of the tets they crossed, by the
     * number of mesh edges that crossed them: [0] one (tet-tet), [1] two (tet-pyramid),
     * [2] three (tet-prism), [3] four (prism-prism), [4] more (a general cavity); and how
     * often a re-triangulation had to be undone for a Steiner point instead. */
    int64_t local_recoveries[5];
    int64_t local_restarts;
    /* The bad tets after, by cause (fm_forced_kind; [FM_FORCED_NONE]: the unforced ones,
     * bad_after - bad_forced), and the smallest dihedral angle (degrees) of the tets that
     * are not forced, bad or not (180 when every tet is forced or there is none). */
    int64_t bad_by_cause[FM_FORCED_KIND_COUNT];
    double min_dihedral_unforced;
} fm_statistics;

/* Validates the model and builds its constrained tetrahedral mesh. The model is not
 * modified and may be freed afterwards. options may be NULL (defaults). */
fm_status fm_mesh_build(const fm_model *model, const fm_options *options, fm_mesh **out,
                        fm_error *error);
void fm_mesh_free(fm_mesh *mesh);

/* Points: input vertices first, in input order, then Steiner points. */
int64_t fm_mesh_num_points(const fm_mesh *mesh);
const double *fm_mesh_points(const fm_mesh *mesh);           /* 3 per point */
const uint8_t *fm_mesh_point_kinds(const fm_mesh *mesh);     /* fm_point_kind per point */
/* The constraint each point was created on, as recovery recorded it (never re-derived
 * from coordinates). point_edge, 2 per point: for an FM_POINT_EDGE point the two input
 * vertices (indices of this mesh's points) of the input edge it lies on, else -1 -1.
 * point_face, 1 per point: for an FM_POINT_FACE point the input face it lies in, for an
 * FM_POINT_EDGE point on an internal diagonal of a polygon's triangulation that
 * polygon's face, else -1. */
const int64_t *fm_mesh_point_edge(const fm_mesh *mesh);
const int64_t *fm_mesh_point_face(const fm_mesh *mesh);
/* Tets: 4 vertex indices each, positively oriented, and the region of each. */
int64_t fm_mesh_num_tets(const fm_mesh *mesh);
const int64_t *fm_mesh_tets(const fm_mesh *mesh);
const int32_t *fm_mesh_tet_regions(const fm_mesh *mesh);
/* Per tet: non-zero when the tet is bad and forced by the input (its cause kind is not
 * FM_FORCED_NONE). */
const uint8_t *fm_mesh_tet_forced(const fm_mesh *mesh);
/* Per tet the certificate of a forced bad tet: its cause (fm_forced_kind, FM_FORCED_NONE
 * for a tet that is not bad or has no input cause) and, 2 per tet, the cause's ids in
 * this mesh's point numbering (input vertices are points 0..input_vertices-1; -1 where
 * the kind has fewer ids). Of several causes the one with the smallest input angle. */
const uint8_t *fm_mesh_tet_forced_kind(const fm_mesh *mesh);
const int64_t *fm_mesh_tet_forced_ids(const fm_mesh *mesh);
/* Constrained triangles: 3 vertex indices each, ordered so that the right-hand-rule
 * normal agrees with the input face's, and per triangle its input face, fragment and
 * the regions on its positive and negative sides. */
int64_t fm_mesh_num_triangles(const fm_mesh *mesh);
const int64_t *fm_mesh_triangles(const fm_mesh *mesh);
const int64_t *fm_mesh_triangle_faces(const fm_mesh *mesh);
const int32_t *fm_mesh_triangle_fragments(const fm_mesh *mesh);
const int32_t *fm_mesh_triangle_region_positive(const fm_mesh *mesh);
const int32_t *fm_mesh_triangle_region_negative(const fm_mesh *mesh);
void fm_mesh_statistics(const fm_mesh *mesh, fm_statistics *stats);

/* The result arrays an adapter can adopt (their element type and layout are those of the
 * accessors above), as they are or with their ids rewritten in place. */
typedef enum fm_mesh_array {
    FM_ARRAY_POINTS = 0,                  /* double, 3 per point */
    FM_ARRAY_POINT_KINDS,                 /* uint8_t per point */
    FM_ARRAY_TETS,                        /* int64_t, 4 per tet */
    FM_ARRAY_TET_REGIONS,                 /* int32_t per tet */
    FM_ARRAY_TRIANGLES,                   /* int64_t, 3 per constrained triangle */
    FM_ARRAY_TRIANGLE_FRAGMENTS,          /* int32_t per constrained triangle */
    FM_ARRAY_TRIANGLE_REGION_POSITIVE,    /* int32_t per constrained triangle */
    FM_ARRAY_TRIANGLE_REGION_NEGATIVE,    /* int32_t per constrained triangle */
    FM_ARRAY_POINT_EDGE,                  /* int64_t, 2 per point */
    FM_ARRAY_POINT_FACE,                  /* int64_t per point */
    FM_ARRAY_TET_FORCED_KIND,             /* uint8_t per tet */
    FM_ARRAY_TET_FORCED_IDS,              /* int64_t, 2 per tet */
    FM_ARRAY_TRIANGLE_FACES,              /* int64_t per constrained triangle */
    FM_ARRAY_COUNT
} fm_mesh_array;

/* Hands one result array over to the caller, who frees it with free(): an adapter adopts
 * it instead of copying it, so that the process holds the mesh once, not twice. The mesh
 * keeps its counts, its statistics and its other arrays; the accessor of a taken array
 * returns NULL from then on, fm_mesh_locate_points refuses with FM_ERR_ARGUMENT once the
 * points, tets or tet regions are taken, fm_mesh_apply_region_seeds once those or a
 * triangle array is (it drops the forced tets' arrays that were taken), and
 * fm_mesh_tet_dihedral_range writes NaN once the points or tets are. NULL when mesh is
 * NULL, which is out of range, or the array was taken before. */
void *fm_mesh_take_array(fm_mesh *mesh, fm_mesh_array which);

/* ------------------------------------------------------------------------------------
 * Preparing a model: merged vertices and patch fragments
 * ---------------------------------------------------------------------------------- */
/* Merges the vertices of m whose coordinates are exactly equal (-0.0 equals 0.0; a vertex
 * with a NaN coordinate is never merged, so that fm_model_validate still names it), so
 * that faces given in separate pieces (several files, a triangle soup) meet conformingly.
 * The merged vertices are numbered in the order of their first occurrence and keep its
 * coordinates; every face index is rewritten to them (an index out of range is left for
 * fm_model_validate to report). vertex_map, when not NULL, has one entry per vertex of m
 * before the call and receives its merged index; vertex i is the first occurrence of its
 * merged vertex exactly when vertex_map[i] is larger than every vertex_map[j], j < i.
 * FM_ERR_MEMORY when an allocation fails (m is then unchanged). */
fm_status fm_model_merge_coincident_vertices(fm_model *m, int64_t *vertex_map, fm_error *error);

/* Gives every face the fragment of its connected patch, for a model whose faces carry no
 * fragment of their own (add them with fragment 0): two faces are in one patch when an
 * edge is used by exactly these two faces and they have the same region pair; an edge
 * used by three or more faces is where fragments meet, so it separates patches. Patches
 * are numbered 0, 1, ... in the order of their first face. Patches follow vertex indices,
 * so merge coincident vertices first. FM_ERR_INDEX_RANGE names a face that uses a vertex
 * that does not exist. */
fm_status fm_model_assign_patch_fragments(fm_model *m, fm_error *error);

/* ------------------------------------------------------------------------------------
 * Finishing the result: point location, region seeds and holes, tet quality
 * ---------------------------------------------------------------------------------- */
/* Locates the n points xyz[3*i..3*i+2] in the mesh exactly (orient3d on the doubles, no
 * tolerance): tet[i] receives the lowest-index tet whose closed volume contains point i
 * (a point on a face, edge or vertex is in every tet around it), or -1 when no tet
 * contains it (outside every region, or a NaN coordinate). One pass over the tets. */
fm_status fm_mesh_locate_points(const fm_mesh *mesh, const double *xyz, int64_t n, int64_t *tet,
                                fm_error *error);

/* What a region seed did (fm_mesh_apply_region_seeds). */
typedef enum fm_seed_outcome {
    FM_SEED_APPLIED = 0,      /* the first seed in its region: the region is the seed's */
    FM_SEED_OTHER_REGION = 1, /* as APPLIED, but the regions keep their ids (no rename) and
                                 the seed's id is not the id of the region it lies in */
    FM_SEED_HOLE = 2,         /* a negative id: its region became exterior */
    FM_SEED_IN_HOLE = 3,      /* the first seed of a region that other_seed made a hole */
    FM_SEED_REPEATED = 4,     /* other_seed, an earlier seed, lies in the same region */
    FM_SEED_SHARED_ID = 5,    /* renamed to the id other_seed gives another region: the two
                                 regions are one now, and other_seed is its seed */
    FM_SEED_ON_INTERFACE = 6, /* on a face between found_region and other_region: ignored */
    FM_SEED_OUTSIDE = 7,      /* in no region: ignored */
    FM_SEED_OUTCOME_COUNT
} fm_seed_outcome;

typedef struct fm_seed_result {
    fm_seed_outcome outcome;
    int32_t found_region; /* the region it lies in, numbered as before the call; FM_EXTERIOR
                             when OUTSIDE */
    int32_t other_region; /* ON_INTERFACE: the region on the other side; else FM_EXTERIOR */
    int32_t region;       /* the id of found_region after the call (FM_EXTERIOR for a hole),
                             FM_EXTERIOR when OUTSIDE or ON_INTERFACE */
    int64_t other_seed;   /* IN_HOLE, REPEATED, SHARED_ID: the seed named there; else -1 */
} fm_seed_result;

/* Applies the n region seeds xyz[3*i..3*i+2] with ids region_ids[i] (NULL: every id 0)
 * to a built mesh, as TetGen's region attributes and holes do. Each seed is located with
 * fm_mesh_locate_points; a seed whose containing tets have two regions is ON_INTERFACE.
 * A seed with a negative id makes its region exterior: its tets are removed, the sides
 * of triangles that face it become FM_EXTERIOR, and triangles exterior on both sides are
 * removed (tets and triangles keep their order; the points all stay, so point indices do
 * not change). Otherwise the lowest-index seed in a region is the region's seed.
 * rename != 0 (with region_ids): every seeded region takes its seed's id, and the regions
 * without a seed are numbered after the largest seed id in the order the tets (then the
 * triangles' positive sides, then their negative sides) meet them: meant for a model
 * built with FM_UNLABELLED, whose regions the flood fill numbered. rename == 0: the
 * regions keep their ids (a seed then only says which region it lies in).
 * results[i] (n entries) receives what seed i did; for each region exactly one seed is
 * APPLIED or OTHER_REGION, the one whose attributes the region takes. The statistics'
 * tets, constrained_triangles and regions describe the mesh afterwards; the quality
 * figures still describe the mesh as built. FM_ERR_REGION_LABEL when the regions without
 * a seed cannot be numbered below 2^31. */
fm_status fm_mesh_apply_region_seeds(fm_mesh *mesh, const double *xyz, const int32_t *region_ids,
                                     int64_t n, int rename, fm_seed_result *results,
                                     fm_error *error);

/* Per tet its smallest and largest dihedral angle in degrees, the measure of the
 * statistics' histograms (fm_mesh_num_tets entries each; either may be NULL). */
void fm_mesh_tet_dihedral_range(const fm_mesh *mesh, double *min_degrees, double *max_degrees);

/* ------------------------------------------------------------------------------------
 * One mesh in parts: the interfaces once, then each part on its own
 * ---------------------------------------------------------------------------------- */
/* A part is a group of regions. The interface stage (fm_interfaces_build) triangulates
 * every input face once, for all parts: the model is meshed without a lattice and
 * without improvement, with the boundary sizing points of the lattice the parts will use
 * (so each face's triangles are about the lattice's local spacing), and the recovered
 * triangles of the faces are kept with their points. A part build (fm_part_build) then
 * meshes one part alone, taking the triangles of every face that bounds one of its
 * regions as frozen: its lattice keeps the guard distance from them and out of a ball
 * around each frozen edge, recovery and the improvement may add and move points inside
 * the part's regions only, a build that could not recover a frozen edge or triangle
 * without a split is run again with the lattice kept farther from it (fm_part_report),
 * and the part fails (FM_ERR_RECOVERY_FAILED, naming the frozen triangle's input face and
 * the point) rather than split a frozen triangle. The union of the part meshes is then one
 * conforming mesh: a triangle between two parts is a face of both, with the same three
 * points (bit-identical coordinates), and each region's volume is the one its frozen
 * triangles enclose. Parts may be built in any order, in separate processes, each with
 * its own copy of the same fm_interfaces (the build is deterministic). */
typedef struct fm_interfaces fm_interfaces;

/* Builds the interfaces of model for the parts part_of_region[r] (num_regions entries,
 * the regions fm_mesh_build finds: the labels of a labelled model, the flood fill's
 * numbering of an unlabelled one; parts numbered 0 .. max, a part may be empty).
 * part_of_region NULL: the regions as the stage finds them (num_regions is ignored), all
 * in part 0, to be split by fm_interfaces_balance.
 * options: the parts' lattice (kind, spacing, relative spacing, coarse spacing), seed,
 * threads and progress; options may be NULL. FM_ERR_ARGUMENT when num_regions is not the
 * model's region count or a part number is negative; the errors of fm_mesh_build. */
fm_status fm_interfaces_build(const fm_model *model, const fm_options *options,
                              const int32_t *part_of_region, int32_t num_regions,
                              fm_interfaces **out, fm_error *error);
void fm_interfaces_free(fm_interfaces *ifc);

/* Splits the regions of ifc into `parts` parts (0 .. parts-1) of about equal work,
 * replacing the parts it was built with: a region's weight is 12 tets per cube of the
 * lattice spacing in the volume its triangles enclose, plus 2 per triangle on its
 * boundary; the regions are taken by decreasing weight (ties: the lower region first),
 * each to the part with the least weight so far (ties: the lower part). Parts stay empty
 * when there are fewer regions than parts. Deterministic: every process that balances
 * the same interfaces gets the same parts. FM_ERR_ARGUMENT when parts < 1. */
fm_status fm_interfaces_balance(fm_interfaces *ifc, int32_t parts, fm_error *error);

int32_t fm_interfaces_num_parts(const fm_interfaces *ifc);
int32_t fm_interfaces_num_regions(const fm_interfaces *ifc);
/* The part of every region (fm_interfaces_num_regions entries). */
const int32_t *fm_interfaces_part_of_region(const fm_interfaces *ifc);
/* The interface points: the input vertices first, in input order (point i is input
 * vertex i), then the Steiner points of the faces' triangles; their kinds
 * (FM_POINT_INPUT, FM_POINT_EDGE or FM_POINT_FACE). The index of a point here is its
 * global id in every part (fm_part_global_ids). */
int64_t fm_interfaces_num_points(const fm_interfaces *ifc);
const double *fm_interfaces_points(const fm_interfaces *ifc);      /* 3 per point */
const uint8_t *fm_interfaces_point_kinds(const fm_interfaces *ifc);
/* The faces' triangles (3 interface points each, right-hand-rule normal towards the
 * positive side), per triangle its input face, fragment and the regions on its two
 * sides. */
int64_t fm_interfaces_num_triangles(const fm_interfaces *ifc);
const int64_t *fm_interfaces_triangles(const fm_interfaces *ifc);
const int64_t *fm_interfaces_triangle_faces(const fm_interfaces *ifc);
const int32_t *fm_interfaces_triangle_fragments(const fm_interfaces *ifc);
const int32_t *fm_interfaces_triangle_region_positive(const fm_interfaces *ifc);
const int32_t *fm_interfaces_triangle_region_negative(const fm_interfaces *ifc);
/* The lattice spacing every part uses (the floor for the adaptive lattice; 0 without a
 * lattice), and the stage's wall and CPU seconds (the CPU time of the calling thread). */
double fm_interfaces_spacing(const fm_interfaces *ifc);
double fm_interfaces_seconds(const fm_interfaces *ifc);
double fm_interfaces_cpu_seconds(const fm_interfaces *ifc);

/* Meshes part `part` of ifc into *out, an fm_mesh as fm_mesh_build makes (every accessor
 * applies). Its points are the part's interface points first (fm_part_num_shared_points
 * of them, in ascending global id), then the points made inside the part; tet regions,
 * triangle faces, fragments and sides are the model's (a triangle between two parts
 * appears in both part meshes, with the same input face and sides); the point kinds and
 * constraints of the shared points are the interface stage's. The lattice (kind and
 * spacing) is the interface stage's; of options the improvement, the quality thresholds,
 * the lattice guard, the budgets, memory limit, seed, threads and progress are used
 * (NULL: defaults). The forced-tet certificates are computed from the part's frozen
 * triangles. FM_ERR_ARGUMENT for a part out of range or empty; FM_ERR_RECOVERY_FAILED
 * when a frozen triangle cannot be recovered without a split; the errors of
 * fm_mesh_build. */
typedef struct fm_part_report {
    int attempts;             /* builds run: after one that could not recover a frozen edge
                                 or triangle without a split, the part is built again with
                                 its lattice kept out of a growing ball around each edge
                                 split (at most 6 builds) */
    int64_t protected_edges;  /* the frozen edges that needed such a ball */
    double seconds, cpu_seconds;  /* wall and calling-thread CPU time of all attempts */
} fm_part_report;
fm_status fm_part_build(const fm_interfaces *ifc, int32_t part, const fm_options *options,
                        fm_part_report *report, fm_mesh **out, fm_error *error);
/* The number of interface points of the part (the first points of its mesh): a part's
 * mesh has fm_mesh_num_points - fm_part_num_shared_points interior points. -1 for a part
 * out of range. */
int64_t fm_part_num_shared_points(const fm_interfaces *ifc, int32_t part);
/* Per point of mesh (built by fm_part_build for this part) its global id, one id per
 * geometric point across all parts: a shared point's interface index, and
 * first_interior_id + k for the k-th interior point. With first_interior_id =
 * fm_interfaces_num_points plus the interior points of the parts before this one (a
 * prefix sum over the parts, MPI_Exscan across ranks) the ids are unique and dense.
 * ids: fm_mesh_num_points entries. FM_ERR_ARGUMENT when mesh is not that part's. */
fm_status fm_part_global_ids(const fm_interfaces *ifc, int32_t part, const fm_mesh *mesh,
                             int64_t first_interior_id, int64_t *ids, fm_error *error);

#ifdef __cplusplus
}
#endif
#endif /* FRAGMESH_H */
