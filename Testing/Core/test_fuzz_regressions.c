/*
 * test_fuzz_regressions.c -- replays the fixed C API fuzz findings of
 * Testing/Fuzz/regressions/c_api through the harness's own decoder (the replay program
 * Testing/Fuzz/replay_c_api.c, included rather than copied): each must validate and mesh
 * consistently (no crash, no hang, no internal error, a mesh with its invariants). Under the
 * asan step of the CI this also catches the use-after-free one of them once caused.
 */
#include "replay_c_api.c"
