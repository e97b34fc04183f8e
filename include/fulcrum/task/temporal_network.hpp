/// @file
/// `TemporalNetwork`: a simple temporal network (difference constraints t_j − t_i ≤ w) with an
/// all-pairs distance matrix (Floyd–Warshall), O(n²) incremental updates, and negative-cycle
/// explanation by constraint labels.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace fulcrum::task {

/// A simple temporal network over n time points. Constraint k: t[to] − t[from] ≤ weight, carrying a
/// caller-chosen label (the relation it encodes) used to explain inconsistencies. The network is
/// consistent iff its distance graph has no negative cycle [Dechter91].
class TemporalNetwork {
 public:
  /// Label for constraints that explain nothing by themselves (structural).
  static constexpr int kNoLabel = -1;
  /// One difference constraint.
  struct Constraint {
    int from;       ///< i
    int to;         ///< j
    double weight;  ///< t_j − t_i ≤ weight [s]
    int label;      ///< caller's label (e.g. relation index), or kNoLabel
  };

  /// A network of `points` time points and no constraints.
  explicit TemporalNetwork(int points = 0) { reset(points); }

  /// Removes every constraint and sizes the network to `points` time points.
  void reset(int points) {
    n_ = points;
    constraints_.clear();
    d_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), kInf);
    for (int i = 0; i < n_; ++i) at(i, i) = 0;
    consistent_ = true;
  }

  /// Records a constraint without updating distances (call `solve()` afterwards).
  void add(int from, int to, double weight, int label = kNoLabel) { constraints_.push_back({from, to, weight, label}); }

  /// All-pairs shortest paths by Floyd–Warshall, O(n³).
  /// @return true if consistent (no negative cycle)
  bool solve() {
    d_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), kInf);
    for (int i = 0; i < n_; ++i) at(i, i) = 0;
    for (const Constraint& c : constraints_) {
      if (c.weight < at(c.from, c.to)) at(c.from, c.to) = c.weight;
    }
    for (int k = 0; k < n_; ++k) {
      for (int i = 0; i < n_; ++i) {
        const double dik = at(i, k);
        if (dik == kInf) continue;
        double* row = &d_[static_cast<std::size_t>(i) * static_cast<std::size_t>(n_)];
        const double* krow = &d_[static_cast<std::size_t>(k) * static_cast<std::size_t>(n_)];
        for (int j = 0; j < n_; ++j) {
          const double v = dik + krow[j];
          if (v < row[j]) row[j] = v;
        }
      }
    }
    consistent_ = true;
    for (int i = 0; i < n_; ++i) consistent_ = consistent_ && at(i, i) >= 0;
    return consistent_;
  }

  /// Adds a constraint and updates the distance matrix in O(n²) (the matrix must be current).
  /// @return false, leaving the matrix unchanged, if the constraint closes a negative cycle
  bool addIncremental(int from, int to, double weight, int label = kNoLabel) {
    if (!consistent_) return false;
    if (weight + at(to, from) < 0) return false;  // would close a negative cycle
    constraints_.push_back({from, to, weight, label});
    if (weight >= at(from, to)) return true;  // implied already
    for (int u = 0; u < n_; ++u) {
      const double du = at(u, from);
      if (du == kInf) continue;
      const double base = du + weight;
      double* row = &d_[static_cast<std::size_t>(u) * static_cast<std::size_t>(n_)];
      const double* trow = &d_[static_cast<std::size_t>(to) * static_cast<std::size_t>(n_)];
      for (int v = 0; v < n_; ++v) {
        const double cand = base + trow[v];
        if (cand < row[v]) row[v] = cand;
      }
    }
    return true;
  }

  /// Shortest-path distance from i to j: the tightest bound on t_j − t_i (+∞ if unconstrained).
  [[nodiscard]] double distance(int i, int j) const noexcept {
    return d_[static_cast<std::size_t>(i) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(j)];
  }
  /// Number of time points.
  [[nodiscard]] int points() const noexcept { return n_; }
  /// Result of the last `solve()` / `addIncremental()`.
  [[nodiscard]] bool consistent() const noexcept { return consistent_; }
  /// The constraints.
  [[nodiscard]] const std::vector<Constraint>& constraints() const noexcept { return constraints_; }
  /// The distance matrix, row-major n×n.
  [[nodiscard]] const std::vector<double>& distances() const noexcept { return d_; }

  /// The labels of the constraints on one negative cycle (Bellman–Ford from a virtual source,
  /// then the predecessor walk), each label once, in cycle order; empty if consistent. A simple
  /// negative cycle is a minimal conflict: dropping any of its constraints removes that cycle.
  [[nodiscard]] std::vector<int> negativeCycleLabels() const {
    std::vector<int> cycle_constraints = negativeCycle();
    std::vector<int> labels;
    for (int k : cycle_constraints) {
      const int l = constraints_[static_cast<std::size_t>(k)].label;
      bool seen = false;
      for (int x : labels) seen = seen || x == l;
      if (!seen) labels.push_back(l);
    }
    return labels;
  }

  /// Indices (into `constraints()`) of the constraints on one negative cycle; empty if none.
  [[nodiscard]] std::vector<int> negativeCycle() const {
    std::vector<double> dist(static_cast<std::size_t>(n_), 0.0);  // virtual source at distance 0 to all
    std::vector<int> pred(static_cast<std::size_t>(n_), -1);
    int last = -1;
    for (int pass = 0; pass < n_; ++pass) {
      last = -1;
      for (std::size_t k = 0; k < constraints_.size(); ++k) {
        const Constraint& c = constraints_[k];
        if (dist[static_cast<std::size_t>(c.from)] + c.weight < dist[static_cast<std::size_t>(c.to)] - 1e-12) {
          dist[static_cast<std::size_t>(c.to)] = dist[static_cast<std::size_t>(c.from)] + c.weight;
          pred[static_cast<std::size_t>(c.to)] = static_cast<int>(k);
          last = c.to;
        }
      }
      if (last < 0) return {};
    }
    // `last` was relaxed in the n-th pass: walk back n steps to land on the cycle.
    int v = last;
    for (int i = 0; i < n_; ++i) v = constraints_[static_cast<std::size_t>(pred[static_cast<std::size_t>(v)])].from;
    std::vector<int> cycle;
    int u = v;
    do {
      const int k = pred[static_cast<std::size_t>(u)];
      cycle.push_back(k);
      u = constraints_[static_cast<std::size_t>(k)].from;
    } while (u != v && cycle.size() <= constraints_.size());
    return {cycle.rbegin(), cycle.rend()};
  }

  /// +∞ distance.
  static constexpr double kInf = std::numeric_limits<double>::infinity();

 private:
  double& at(int i, int j) noexcept {
    return d_[static_cast<std::size_t>(i) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(j)];
  }

  int n_ = 0;
  std::vector<Constraint> constraints_;
  std::vector<double> d_;
  bool consistent_ = true;
};

}  // namespace fulcrum::task
