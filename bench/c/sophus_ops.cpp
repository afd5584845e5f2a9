// Sophus SO3 anchors for bench/c/harness.c, compiled only when a Sophus checkout is found
// (SOPHUS_DIR, see docs/benchmarks.md); Sophus itself is never part of this repository.
// Same convention as eigen_ops.cpp: one C signature per op, called through a function
// pointer, Sophus's own xyzw storage read in place (Eigen::Map, no normalization).
#include <sophus/so3.hpp>

#define NOINLINE __attribute__((noinline))

extern "C" {

// SO3::log: unit quaternion (x, y, z, w) -> rotation vector (3)
NOINLINE void sophus_log(const double *a, double *o)
{
    Eigen::Map<const Sophus::SO3d> R(a);
    Eigen::Map<Eigen::Vector3d> out(o);
    out = R.log();
}

// SO3::exp: rotation vector (3) -> unit quaternion (x, y, z, w)
NOINLINE void sophus_exp(const double *a, double *o)
{
    Eigen::Map<const Eigen::Vector3d> r(a);
    Eigen::Map<Eigen::Quaterniond> out(o);
    out = Sophus::SO3d::exp(r).unit_quaternion();
}
}
