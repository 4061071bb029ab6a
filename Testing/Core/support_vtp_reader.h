/*
 * support_vtp_reader.h -- a small reader of ASCII VTK XML PolyData fragment models
 * (the encoding of shared/data/README.md) for the tests.
 */
#ifndef FRAGMESH_TEST_VTP_READER_H
#define FRAGMESH_TEST_VTP_READER_H

#include <stddef.h>

#include "fragmesh.h"

/* Reads the .vtp at path and builds *out with the public API: the Points, the Polys'
 * connectivity and offsets, and the cell arrays FragmentId, RegionPositive and
 * RegionNegative found by Name (Int32/Int64/Float32/Float64, format="ascii"; the XML
 * must have one Piece). A missing FragmentId gives fragment 0 everywhere; missing
 * region arrays give FM_UNLABELLED on both sides. Returns 0 on success; otherwise -1,
 * *out = NULL, and err (errlen bytes) says what is wrong with the file. */
int read_fragment_vtp(const char *path, fm_model **out, char *err, size_t errlen);

#endif
