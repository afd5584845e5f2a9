// Eigen 3.4 anchors for bench/c/harness.c: each op behind the same C signature as the
// generated qs_* function it is compared with, so both pay one indirect call per element.
// Eigen stores quaternions as (x, y, z, w); the harness gives Eigen its own xyzw arrays.
#include <Eigen/Geometry>

using Eigen::Map;
using Eigen::Quaterniond;
using Eigen::Vector3d;

#define NOINLINE __attribute__((noinline))

extern "C" {

NOINLINE void eigen_multiply(const double *a, const double *b, double *o)
{
    Map<const Quaterniond> q(a), p(b);
    Map<Quaterniond> out(o);
    out = q * p;
}

NOINLINE void eigen_rotate(const double *a, const double *b, double *o)
{
    Map<const Quaterniond> q(a);
    Map<const Vector3d> v(b);
    Map<Vector3d> out(o);
    out = q * v;  // q._transformVector(v)
}

NOINLINE void eigen_to_matrix(const double *a, double *o)
{
    Map<const Quaterniond> q(a);
    Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(o);
    out = q.toRotationMatrix();
}

NOINLINE void eigen_slerp(const double *a, const double *b, double t, double *o)
{
    Map<const Quaterniond> q0(a), q1(b);
    Map<Quaterniond> out(o);
    out = q0.slerp(t, q1);  // shortest path
}

}
