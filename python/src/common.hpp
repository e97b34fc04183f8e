// Shared by the binding translation units: array conversion that names the argument, and the
// exceptions a failed status or bad input raises in Python.
#pragma once

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/task/task.hpp"

namespace fulcrum::python {

namespace py = pybind11;

/// A C++ status that is not kOk, on its way to Python's `fulcrum.StatusError`.
class StatusFailure : public std::runtime_error {
 public:
  StatusFailure(Status status, const std::string& where)
      : std::runtime_error(where + ": " + core::toString(status)), status_(status) {}
  [[nodiscard]] Status status() const noexcept { return status_; }

 private:
  Status status_;
};

/// Raises `fulcrum.StatusError` unless `s` is kOk.
inline void check(Status s, const char* where) {
  if (s != Status::kOk) throw StatusFailure(s, where);
}

/// A float64 C-contiguous view of `obj` (converted if needed).
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `obj` as an array of exactly `shape`, or ValueError naming `name` and both shapes.
inline Array shaped(const py::handle& obj, const char* name, std::initializer_list<py::ssize_t> shape) {
  Array a = Array::ensure(obj);
  if (!a) throw py::value_error(std::string(name) + ": expected an array of numbers");
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  py::ssize_t i = 0;
  for (py::ssize_t s : shape) ok = ok && a.shape(i++) == s;
  if (ok) return a;
  // The message only on failure: a call with the right shape builds no string.
  const auto text = [](auto first, auto last) {
    std::string t = "(";
    for (auto it = first; it != last; ++it) t += (it == first ? "" : ", ") + std::to_string(*it);
    return t + (last - first == 1 ? ",)" : ")");
  };
  throw py::value_error(std::string(name) + ": expected shape " + text(shape.begin(), shape.end()) + ", got " +
                        text(a.shape(), a.shape() + a.ndim()));
}

/// An N-vector from a 1-D array of length N.
template <int N>
Eigen::Matrix<double, N, 1> vec(const py::handle& obj, const char* name) {
  const Array a = shaped(obj, name, {N});
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = a.at(i);
  return v;
}

/// A pose from a 4×4 homogeneous matrix (the last row is not checked here; the C++ checks rigidity).
inline Eigen::Isometry3d pose(const py::handle& obj, const char* name) {
  const Array a = shaped(obj, name, {4, 4});
  Eigen::Isometry3d T;
  T.matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data());
  return T;
}

/// A 4×4 array of a pose.
inline py::array_t<double> array(const Eigen::Isometry3d& T) {
  py::array_t<double> a({4, 4});
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.mutable_data()) = T.matrix();
  return a;
}

/// A 1-D array of a vector.
template <class Derived>
py::array_t<double> array(const Eigen::MatrixBase<Derived>& v) {
  py::array_t<double> a(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_at(i) = v(i);
  return a;
}

/// A 2-D array of a matrix.
template <class Derived>
py::array_t<double> array2(const Eigen::MatrixBase<Derived>& M) {
  py::array_t<double> a({static_cast<py::ssize_t>(M.rows()), static_cast<py::ssize_t>(M.cols())});
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) a.mutable_at(i, j) = M(i, j);
  return a;
}

/// A 1-D array as doubles, or ValueError naming `name`.
inline std::vector<double> doubles(const py::handle& obj, const char* name) {
  const Array a = Array::ensure(obj);
  if (!a || a.ndim() != 1) throw py::value_error(std::string(name) + ": expected a 1-D array");
  return {a.data(), a.data() + a.shape(0)};
}

/// A 1-D array of doubles.
inline py::array_t<double> array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// (n, 3) rows as 3-vectors, or ValueError naming `name`.
inline std::vector<Eigen::Vector3d> vectors3(const py::handle& obj, const char* name) {
  const Array a = Array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) throw py::value_error(std::string(name) + ": expected an (n, 3) array");
  std::vector<Eigen::Vector3d> v(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) v[static_cast<std::size_t>(i)] = {a.at(i, 0), a.at(i, 1), a.at(i, 2)};
  return v;
}

/// An (n, 3) array of 3-vectors.
inline py::array_t<double> rows3(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < 3; ++j) a.mutable_at(static_cast<py::ssize_t>(i), j) = v[i](j);
  return a;
}

void bindKinematics(py::module_& m);
void bindIo(py::module_& m);
void bindTrajectory(py::module_& m);
void bindTask(py::module_& m);
void bindSkill(py::module_& m);
void bindSkillKnowledge(py::module_& m);
void bindVision(py::module_& m);
void bindFem(py::module_& m);
void bindHaptics(py::module_& m);

/// InvalidInput naming the relation unless every relation of `t` names tasklets of `t` (a Task built
/// field by field in Python may not; the planner indexes them unchecked, `Task::validate` reports them).
void checkRelationIndices(const task::Task& t);

}  // namespace fulcrum::python
