// seamgen — the symmetric positive definite systems of the flattening
// (LSCM, Tutte, ARAP's global step), solved dense where they are small.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace seamgen::atlas_detail {

// A symmetric positive definite system from its triplets (duplicates summed):
// small ones as a dense Cholesky factor, the others as a sparse LDLT with
// AMD ordering. Most charts of a low-poly part have tens of vertices, where
// the sparse solver's ordering, symbolic analysis and triplet sorting cost
// far more than n³/3 flops of a dense factorisation.
class SpdSolver {
 public:
  using SpMat = Eigen::SparseMatrix<double>;
  using Trip = Eigen::Triplet<double>;
  static constexpr int kDenseMax = 64;

  // Factors the n×n matrix; false when it is not positive definite.
  bool compute(int n, const std::vector<Trip>& trips) {
    use_sparse_ = false;
    if (n <= kDenseMax) {
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
      for (const Trip& t : trips) a(t.row(), t.col()) += t.value();
      dense_.compute(a);
      if (dense_.info() == Eigen::Success) return true;
    }
    SpMat m(n, n);
    m.setFromTriplets(trips.begin(), trips.end());
    sparse_ = std::make_unique<Eigen::SimplicialLDLT<SpMat>>(m);
    use_sparse_ = true;
    return sparse_->info() == Eigen::Success;
  }
  // Whether compute() made a dense factor (false: the sparse one, also where
  // a dense factorisation failed).
  bool dense() const { return !use_sparse_; }
  // x with A x = b, column by column; false when the solve failed.
  template <class Rhs>
  bool solve(const Rhs& b, Eigen::MatrixXd& x) const {
    if (!use_sparse_) {
      x = dense_.solve(b);
      return true;
    }
    x = sparse_->solve(b);
    return sparse_->info() == Eigen::Success;
  }

 private:
  bool use_sparse_ = false;
  Eigen::LLT<Eigen::MatrixXd> dense_;
  std::unique_ptr<Eigen::SimplicialLDLT<SpMat>> sparse_;
};

}  // namespace seamgen::atlas_detail
