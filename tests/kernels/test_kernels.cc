// Every kernel, on every compiled Highway target this CPU supports, against
// its scalar reference (seamgen::kernels::ref), over sizes 0..33
// (= 2 * 16 + 1, two AVX-512 float vectors plus one) and the model's real
// shapes, with inputs and outputs at unaligned addresses (one float past a
// vector's start). Tolerances are stated per kernel next to each check.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "seamgen/kernels/kernels.h"

namespace sk = seamgen::kernels;

namespace {

constexpr float kEps = 1.1920929e-7f;  // float machine epsilon

// Sizes 0..2*lanes+1 for the widest target, then real model shapes.
std::vector<size_t> test_sizes() {
  std::vector<size_t> s;
  for (size_t n = 0; n <= 33; ++n) s.push_back(n);
  for (size_t n : {96, 128, 192, 256, 384, 512, 2048}) s.push_back(n);
  return s;
}

std::set<std::string>& tested_targets() {
  static std::set<std::string> names;
  return names;
}

// Runs body once per supported compiled target with dispatch forced to it.
void for_each_target(const std::function<void()>& body) {
  const std::vector<int64_t> targets = sk::testing::supported_targets();
  REQUIRE(!targets.empty());
  for (int64_t t : targets) {
    sk::testing::force_target(t);
    const std::string name = sk::testing::target_name(t);
    INFO("SIMD target " << name);
    REQUIRE(name == sk::simd_target());  // dispatch really switched
    tested_targets().insert(name);
    body();
  }
  sk::testing::force_target(0);
}

// A float array whose data() is one float past a 64-byte boundary.
class Buf {
 public:
  explicit Buf(size_t n, float fill = 0.0f) : storage_(n + 32, fill) {
    const auto addr = reinterpret_cast<uintptr_t>(storage_.data());
    const size_t skip = ((64 - addr % 64) % 64) / sizeof(float) + 1;
    p_ = storage_.data() + skip;
  }
  float* data() { return p_; }
  const float* data() const { return p_; }
  float& operator[](size_t i) { return p_[i]; }
  float operator[](size_t i) const { return p_[i]; }

 private:
  std::vector<float> storage_;
  float* p_;
};

struct Rng {
  std::mt19937 gen{12345};
  float uniform(float lo, float hi) {
    return std::uniform_real_distribution<float>(lo, hi)(gen);
  }
  void fill(Buf& b, size_t n, float lo = -1.0f, float hi = 1.0f) {
    for (size_t i = 0; i < n; ++i) b[i] = uniform(lo, hi);
  }
};

std::vector<sk::bf16> to_bf16(const Buf& b, size_t n, size_t pad_front = 1) {
  // pad_front elements shift the data to an odd (unaligned) address.
  std::vector<sk::bf16> out(n + pad_front + 1);
  for (size_t i = 0; i < n; ++i) out[pad_front + i] = sk::f32_to_bf16(b[i]);
  return out;
}

// Rigorous bound for two different float summation orders of sum a_i b_i:
// each is within n*eps*sum|a_i b_i| of the exact value.
float dot_tol(const float* a, const float* b, size_t n) {
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) s += std::fabs(double{a[i]} * b[i]);
  return static_cast<float>(2.0 * (n + 2) * kEps * s) + 1e-30f;
}

float dot_tol_bf16(const float* a, const sk::bf16* b, size_t n) {
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) s += std::fabs(double{a[i]} * sk::bf16_to_f32(b[i]));
  return static_cast<float>(2.0 * (n + 2) * kEps * s) + 1e-30f;
}

}  // namespace

TEST_CASE("kernels: bf16 conversion rounds to nearest even", "[kernels]") {
  CHECK(sk::f32_to_bf16(1.0f).bits == 0x3F80);
  CHECK(sk::bf16_to_f32(sk::bf16{0x3F80}) == 1.0f);
  // 1 + 2^-8 is a tie between 1 and 1 + 2^-7: rounds to even (1).
  CHECK(sk::f32_to_bf16(1.00390625f).bits == 0x3F80);
  // 1 + 3 * 2^-8 is a tie: rounds to even (1 + 2^-6).
  CHECK(sk::f32_to_bf16(1.01171875f).bits == 0x3F82);
  CHECK(std::isnan(sk::bf16_to_f32(sk::f32_to_bf16(NAN))));
}

TEST_CASE("kernels: dot f32", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t n : test_sizes()) {
      INFO("n = " << n);
      Buf a(n), b(n);
      rng.fill(a, n);
      rng.fill(b, n);
      // Tolerance: 2 (n + 2) eps sum|a_i b_i| (two summation orders).
      CHECK(std::fabs(sk::dot(a.data(), b.data(), n) - sk::ref::dot(a.data(), b.data(), n)) <=
            dot_tol(a.data(), b.data(), n));
    }
  });
}

TEST_CASE("kernels: gemv, with and without bias", "[kernels]") {
  Rng rng;
  std::vector<std::pair<size_t, size_t>> shapes;  // rows, cols
  for (size_t n = 0; n <= 33; ++n) shapes.push_back({n, n});
  for (size_t n : {1, 5, 17, 33}) shapes.push_back({n, 2 * n + 1});
  for (size_t d : {96, 128, 256, 512}) {
    shapes.push_back({4 * d, d});  // FFN up
    shapes.push_back({d, 4 * d});  // FFN down
    shapes.push_back({3 * d, d});  // fused QKV
  }
  for_each_target([&] {
    for (auto [rows, cols] : shapes) {
      INFO("rows = " << rows << " cols = " << cols);
      Buf W(rows * cols), x(cols), bias(rows), y(rows), y_ref(rows);
      rng.fill(W, rows * cols);
      rng.fill(x, cols);
      rng.fill(bias, rows);
      for (const float* pbias : {static_cast<const float*>(nullptr), static_cast<const float*>(bias.data())}) {
        sk::gemv(W.data(), x.data(), pbias, y.data(), rows, cols);
        sk::ref::gemv(W.data(), x.data(), pbias, y_ref.data(), rows, cols);
        for (size_t r = 0; r < rows; ++r) {
          // Tolerance: dot bound of the row, plus eps |y| for the bias add.
          REQUIRE(std::fabs(y[r] - y_ref[r]) <=
                  dot_tol(W.data() + r * cols, x.data(), cols) + 2 * kEps * std::fabs(y_ref[r]));
        }
      }
    }
  });
}

TEST_CASE("kernels: gemm Y = X W^T + bias", "[kernels]") {
  Rng rng;
  struct Shape { size_t m, k, n; };
  std::vector<Shape> shapes;
  for (size_t m : {0, 1, 3, 4, 5, 9}) {
    for (size_t k : {0, 1, 7, 16, 33}) {
      for (size_t n : {0, 1, 7, 16, 33, 63, 64, 65, 130}) shapes.push_back({m, k, n});
    }
  }
  shapes.push_back({64, 128, 512});   // encoder layer, d = 128
  shapes.push_back({37, 96, 384});    // d = 96, 4d out
  shapes.push_back({13, 512, 2048});  // d = 512 FFN up
  for_each_target([&] {
    for (const Shape& s : shapes) {
      INFO("m = " << s.m << " k = " << s.k << " n = " << s.n);
      Buf X(s.m * s.k), W(s.n * s.k), bias(s.n), Y(s.m * s.n), Y_ref(s.m * s.n);
      rng.fill(X, s.m * s.k);
      rng.fill(W, s.n * s.k);
      rng.fill(bias, s.n);
      for (const float* pbias : {static_cast<const float*>(nullptr), static_cast<const float*>(bias.data())}) {
        sk::gemm(X.data(), W.data(), pbias, Y.data(), s.m, s.k, s.n);
        sk::ref::gemm(X.data(), W.data(), pbias, Y_ref.data(), s.m, s.k, s.n);
        for (size_t i = 0; i < s.m; ++i) {
          for (size_t j = 0; j < s.n; ++j) {
            const float ref = Y_ref[i * s.n + j];
            // Tolerance: dot bound (k + bias terms) of that output.
            REQUIRE(std::fabs(Y[i * s.n + j] - ref) <=
                    dot_tol(X.data() + i * s.k, W.data() + j * s.k, s.k) +
                        2 * kEps * (std::fabs(ref) + 1.0f));
          }
        }
      }
    }
  });
}

TEST_CASE("kernels: gemv_trans y = A^T x at a row stride", "[kernels]") {
  Rng rng;
  std::vector<std::pair<size_t, size_t>> shapes;  // k, n
  for (size_t n = 0; n <= 33; ++n) {
    shapes.push_back({n, n});
    shapes.push_back({1, n});
    shapes.push_back({32, n});  // keys transposed: d_head rows, n positions
  }
  for (size_t n : {47, 63, 64, 65, 80, 97, 128, 201, 400}) {
    shapes.push_back({32, n});
    shapes.push_back({n, 32});  // value rows: n positions, d_head columns
    shapes.push_back({n, 16});
    shapes.push_back({7, n});
  }
  for_each_target([&] {
    for (auto [k, n] : shapes) {
      for (size_t pad : {size_t{0}, size_t{3}}) {
        const size_t lda = n + pad;
        INFO("k = " << k << " n = " << n << " lda = " << lda);
        // Sentinel after the last row's n columns: must never be read as data
        // (NaN would poison the result) nor written.
        Buf A(k * lda + 1, std::nanf("")), x(k), y(n + 1, 7.0f), y_ref(n);
        for (size_t p = 0; p < k; ++p)
          for (size_t c = 0; c < n; ++c) A[p * lda + c] = rng.uniform(-1.0f, 1.0f);
        rng.fill(x, k);
        sk::gemv_trans(A.data(), lda, x.data(), y.data(), k, n);
        sk::ref::gemv_trans(A.data(), lda, x.data(), y_ref.data(), k, n);
        for (size_t c = 0; c < n; ++c) {
          double s = 0.0;
          for (size_t p = 0; p < k; ++p) s += std::fabs(double{x[p]} * A[p * lda + c]);
          REQUIRE(std::fabs(y[c] - y_ref[c]) <= static_cast<float>(2.0 * (k + 2) * kEps * s) + 1e-30f);
        }
        REQUIRE(y[n] == 7.0f);
      }
    }
  });
}

TEST_CASE("kernels: packed gemv and gemm (Panels) match the references", "[kernels]") {
  Rng rng;
  struct Shape { size_t m, k, n; };
  std::vector<Shape> shapes;
  // n around the panel width (64) and every sub-panel width; k odd and even.
  for (size_t n = 0; n <= 33; ++n) shapes.push_back({n % 6, n, n});
  for (size_t k : {0, 1, 2, 7, 33}) {
    for (size_t n : {1, 15, 16, 17, 31, 32, 33, 48, 63, 64, 65, 127, 128, 129, 130}) {
      for (size_t m : {1, 4, 5}) shapes.push_back({m, k, n});
    }
  }
  for (size_t d : {96, 128, 256, 512}) {
    shapes.push_back({7, d, 4 * d});   // FFN up
    shapes.push_back({6, 4 * d, d});   // FFN down
    shapes.push_back({5, d, 3 * d});   // fused QKV
  }
  shapes.push_back({64, 128, 512});
  shapes.push_back({37, 96, 384});
  // Packed once, outside the target loop: the layout is target-independent.
  struct Packed {
    Shape s;
    Buf W, X, x, bias;
    std::vector<sk::bf16> Wb;
    sk::PackedMatrix P32, P16;
  };
  std::vector<std::unique_ptr<Packed>> cases;
  for (const Shape& s : shapes) {
    auto c = std::make_unique<Packed>(Packed{s, Buf(s.n * s.k), Buf(s.m * s.k), Buf(s.k), Buf(s.n), {}, {}, {}});
    rng.fill(c->W, s.n * s.k);
    rng.fill(c->X, s.m * s.k);
    rng.fill(c->x, s.k);
    rng.fill(c->bias, s.n);
    c->Wb = to_bf16(c->W, s.n * s.k);
    c->P32 = sk::PackedMatrix::pack(c->W.data(), s.n, s.k);
    c->P16 = sk::PackedMatrix::pack(c->Wb.data() + 1, s.n, s.k);
    REQUIRE(c->P32.rows() == s.n);
    REQUIRE(c->P32.cols() == s.k);
    REQUIRE(!c->P32.is_bf16());
    REQUIRE(c->P16.is_bf16());
    REQUIRE(reinterpret_cast<uintptr_t>(c->P32.f32()) % 64 == 0);
    cases.push_back(std::move(c));
  }
  for_each_target([&] {
    for (const auto& c : cases) {
      const Shape& s = c->s;
      INFO("m = " << s.m << " k = " << s.k << " n = " << s.n);
      const sk::bf16* pWb = c->Wb.data() + 1;
      Buf y(s.n + 1, 7.0f), y_ref(s.n), Y(s.m * s.n + 1, 7.0f), Y_ref(s.m * s.n);
      for (const float* pbias : {static_cast<const float*>(nullptr), static_cast<const float*>(c->bias.data())}) {
        // GEMV, f32 then bf16 weights.
        sk::gemv(c->P32.panels(), c->x.data(), pbias, y.data());
        sk::ref::gemv(c->W.data(), c->x.data(), pbias, y_ref.data(), s.n, s.k);
        for (size_t r = 0; r < s.n; ++r) {
          REQUIRE(std::fabs(y[r] - y_ref[r]) <=
                  dot_tol(c->W.data() + r * s.k, c->x.data(), s.k) + 2 * kEps * std::fabs(y_ref[r]));
        }
        REQUIRE(y[s.n] == 7.0f);  // nothing written past n
        // The same panels as raw panels (Panels::of_f32), with NaN in
        // the padding columns (read, never stored).
        if (s.k > 0 && s.n % sk::kPackedPanel != 0) {
          const size_t panels = (s.n + sk::kPackedPanel - 1) / sk::kPackedPanel;
          std::vector<float> raw(c->P32.f32(), c->P32.f32() + panels * s.k * sk::kPackedPanel);
          for (size_t p = 0; p < s.k; ++p)
            for (size_t col = s.n % sk::kPackedPanel; col < sk::kPackedPanel; ++col)
              raw[(panels - 1) * s.k * sk::kPackedPanel + p * sk::kPackedPanel + col] = std::nanf("");
          Buf y2(s.n + 1, 7.0f);
          sk::gemv(sk::Panels::of_f32(raw.data(), s.n, s.k), c->x.data(), pbias, y2.data());
          for (size_t r = 0; r < s.n; ++r) REQUIRE(y2[r] == y[r]);
          REQUIRE(y2[s.n] == 7.0f);
          // gemm on the same poisoned raw panels equals gemm on the matrix.
          if (s.m > 0) {
            Buf Y1(s.m * s.n + 1, 7.0f), Y2(s.m * s.n + 1, 7.0f);
            sk::gemm(c->X.data(), c->P32.panels(), pbias, Y1.data(), s.m);
            sk::gemm(c->X.data(), sk::Panels::of_f32(raw.data(), s.n, s.k), pbias, Y2.data(), s.m);
            for (size_t i = 0; i < s.m * s.n; ++i) REQUIRE(Y2[i] == Y1[i]);
            REQUIRE(Y2[s.m * s.n] == 7.0f);
          }
        }
        sk::gemv(c->P16.panels(), c->x.data(), pbias, y.data());
        sk::ref::gemv(pWb, c->x.data(), pbias, y_ref.data(), s.n, s.k);
        for (size_t r = 0; r < s.n; ++r) {
          REQUIRE(std::fabs(y[r] - y_ref[r]) <=
                  dot_tol_bf16(c->x.data(), pWb + r * s.k, s.k) + 2 * kEps * std::fabs(y_ref[r]));
        }
        REQUIRE(y[s.n] == 7.0f);
        // GEMM, f32 then bf16 weights.
        for (int is_bf16 = 0; is_bf16 < 2; ++is_bf16) {
          if (is_bf16) {
            sk::gemm(c->X.data(), c->P16.panels(), pbias, Y.data(), s.m);
            sk::ref::gemm(c->X.data(), pWb, pbias, Y_ref.data(), s.m, s.k, s.n);
          } else {
            sk::gemm(c->X.data(), c->P32.panels(), pbias, Y.data(), s.m);
            sk::ref::gemm(c->X.data(), c->W.data(), pbias, Y_ref.data(), s.m, s.k, s.n);
          }
          for (size_t i = 0; i < s.m; ++i) {
            for (size_t j = 0; j < s.n; ++j) {
              const float ref = Y_ref[i * s.n + j];
              const float tol = is_bf16 ? dot_tol_bf16(c->X.data() + i * s.k, pWb + j * s.k, s.k)
                                        : dot_tol(c->X.data() + i * s.k, c->W.data() + j * s.k, s.k);
              REQUIRE(std::fabs(Y[i * s.n + j] - ref) <= tol + 2 * kEps * (std::fabs(ref) + 1.0f));
            }
          }
          REQUIRE(Y[s.m * s.n] == 7.0f);
        }
      }
    }
  });
}

TEST_CASE("kernels: gemv_rows equals one gemv per row, bit for bit", "[kernels]") {
  // The decoder steps of several sequences side by side (Session::forward_rows)
  // must give each sequence the numbers it gets alone, so the comparison is
  // exact: every row count up to two row groups and a remainder, n around the
  // panel and half-panel widths, k odd and even, with and without bias.
  Rng rng;
  struct Shape { size_t k, n; };
  std::vector<Shape> shapes;
  for (size_t k : {1, 2, 7, 33, 128})
    for (size_t n : {1, 8, 15, 16, 17, 31, 32, 33, 40, 48, 63, 64, 65, 100, 129}) shapes.push_back({k, n});
  shapes.push_back({128, 384});  // the decoder's fused QKV
  shapes.push_back({128, 512});  // FFN up
  shapes.push_back({512, 128});  // FFN down
  constexpr size_t kMaxRows = 14;
  for (const Shape& s : shapes) {
    Buf W(s.n * s.k), X(kMaxRows * s.k), bias(s.n);
    rng.fill(W, s.n * s.k);
    rng.fill(X, kMaxRows * s.k);
    rng.fill(bias, s.n);
    const std::vector<sk::bf16> Wb = to_bf16(W, s.n * s.k);
    const sk::PackedMatrix P16 = sk::PackedMatrix::pack(Wb.data() + 1, s.n, s.k);
    const sk::PackedMatrix P32 = sk::PackedMatrix::pack(W.data(), s.n, s.k);
    for_each_target([&] {
      for (const sk::PackedMatrix* P : {&P16, &P32}) {
        for (const float* pbias : {static_cast<const float*>(nullptr), static_cast<const float*>(bias.data())}) {
          for (size_t m = 1; m <= kMaxRows; ++m) {
            INFO("k = " << s.k << " n = " << s.n << " m = " << m << (P == &P16 ? " bf16" : " f32")
                        << (pbias ? " bias" : ""));
            Buf Y(m * s.n + 1, 7.0f), y(s.n);
            sk::gemv_rows(P->panels(), X.data(), pbias, Y.data(), m);
            REQUIRE(Y[m * s.n] == 7.0f);  // nothing written past m rows
            for (size_t i = 0; i < m; ++i) {
              sk::gemv(P->panels(), X.data() + i * s.k, pbias, y.data());
              REQUIRE(std::memcmp(Y.data() + i * s.n, y.data(), s.n * sizeof(float)) == 0);
            }
          }
        }
      }
    });
  }
}

TEST_CASE("kernels: packed gemm over row blocks and odd shapes", "[kernels]") {
  // m = 0..13 rows (row blocks of 4 and every remainder), then larger m; k
  // and n odd and even around the vector and panel widths.
  Rng rng;
  struct Shape { size_t m, k, n; };
  std::vector<Shape> shapes;
  for (size_t m = 0; m <= 13; ++m) {
    for (size_t k : {1, 2, 17, 33}) {
      for (size_t n : {1, 16, 17, 33, 64, 65, 130}) shapes.push_back({m, k, n});
    }
  }
  shapes.push_back({100, 512, 65});
  shapes.push_back({53, 512, 128});
  shapes.push_back({257, 128, 129});
  for_each_target([&] {
    for (const Shape& s : shapes) {
      INFO("m = " << s.m << " k = " << s.k << " n = " << s.n);
      Buf W(s.n * s.k), X(s.m * s.k), bias(s.n);
      rng.fill(W, s.n * s.k);
      rng.fill(X, s.m * s.k);
      rng.fill(bias, s.n);
      const sk::PackedMatrix P = sk::PackedMatrix::pack(W.data(), s.n, s.k);
      Buf Y0(s.m * s.n + 1, 7.0f), Y_ref(s.m * s.n);
      sk::ref::gemm(X.data(), W.data(), bias.data(), Y_ref.data(), s.m, s.k, s.n);
      sk::gemm(X.data(), P.panels(), bias.data(), Y0.data(), s.m);
      for (size_t i = 0; i < s.m; ++i) {
        for (size_t j = 0; j < s.n; ++j) {
          const float ref = Y_ref[i * s.n + j];
          REQUIRE(std::fabs(Y0[i * s.n + j] - ref) <=
                  dot_tol(X.data() + i * s.k, W.data() + j * s.k, s.k) + 2 * kEps * (std::fabs(ref) + 1.0f));
        }
      }
      REQUIRE(Y0[s.m * s.n] == 7.0f);
    }
  });
}

TEST_CASE("kernels: packed gemm, Products::kBF16, matches the bf16-product reference", "[kernels]") {
  // Against ref::gemm_bf16_products (X and W rounded to bf16, f32 sums), on
  // every target, with vdpbf16ps where the CPU has it and with the f32-FMA
  // path; f32 and bf16 weight sources (the same bf16 values), unaligned X,
  // bias and Y, nothing written past m * n.
  Rng rng;
  struct Shape { size_t m, k, n; };
  std::vector<Shape> shapes;
  for (size_t n = 0; n <= 33; ++n) shapes.push_back({n % 8, n, n});
  for (size_t m = 1; m <= 13; ++m) {
    for (size_t k : {0, 1, 2, 3, 16, 17, 33}) {
      for (size_t n : {1, 15, 16, 17, 33, 64, 65, 130}) shapes.push_back({m, k, n});
    }
  }
  for (size_t d : {128, 256}) {
    shapes.push_back({7, d, 4 * d});
    shapes.push_back({6, 4 * d, d});
  }
  shapes.push_back({100, 512, 65});
  shapes.push_back({257, 128, 129});
  shapes.push_back({64, 38, 128});
  for (const Shape& s : shapes) {
    INFO("m = " << s.m << " k = " << s.k << " n = " << s.n);
    Buf W(s.n * s.k), X(s.m * s.k), bias(s.n);
    rng.fill(W, s.n * s.k);
    rng.fill(X, s.m * s.k, -3.0f, 3.0f);
    rng.fill(bias, s.n);
    const std::vector<sk::bf16> Wb = to_bf16(W, s.n * s.k);
    Buf Wr(s.n * s.k);  // W rounded to bf16
    for (size_t i = 0; i < s.n * s.k; ++i) Wr[i] = sk::bf16_to_f32(Wb[1 + i]);
    const sk::PackedMatrix P32 = sk::PackedMatrix::pack(W.data(), s.n, s.k);
    const sk::PackedMatrix P16 = sk::PackedMatrix::pack(Wb.data() + 1, s.n, s.k);
    REQUIRE(reinterpret_cast<uintptr_t>(P32.pairs()) % 64 == 0);
    Buf Xr(s.m * s.k);  // X rounded to bf16
    for (size_t i = 0; i < s.m * s.k; ++i) Xr[i] = sk::bf16_to_f32(sk::f32_to_bf16(X[i]));
    for (const float* pbias : {static_cast<const float*>(nullptr), static_cast<const float*>(bias.data())}) {
      Buf Y_ref(s.m * s.n);
      sk::ref::gemm_bf16_products(X.data(), W.data(), pbias, Y_ref.data(), s.m, s.k, s.n);
      for_each_target([&] {
        for (int dot = 1; dot >= 0; --dot) {
          sk::testing::use_bf16_dot(dot != 0);
          for (const sk::PackedMatrix* P : {&P32, &P16}) {
            INFO("dot " << dot << (P == &P16 ? " bf16 source" : " f32 source"));
            Buf Y(s.m * s.n + 1, 7.0f);
            sk::gemm(X.data(), P->panels(), pbias, Y.data(), s.m, sk::Products::kBF16);
            for (size_t i = 0; i < s.m; ++i) {
              for (size_t j = 0; j < s.n; ++j) {
                const float ref = Y_ref[i * s.n + j];
                REQUIRE(std::fabs(Y[i * s.n + j] - ref) <=
                        dot_tol(Xr.data() + i * s.k, Wr.data() + j * s.k, s.k) +
                            2 * kEps * (std::fabs(ref) + 1.0f));
              }
            }
            REQUIRE(Y[s.m * s.n] == 7.0f);
          }
        }
        sk::testing::use_bf16_dot(true);
      });
    }
  }
}

TEST_CASE("kernels: Products::kBF16 rounds X to nearest even, and vdpbf16ps equals the f32 path", "[kernels]") {
  // k = 2, one output: y = bf16(x0) w0 + bf16(x1) w1 with ties in x.
  const float w[2] = {1.0f, 1.0f};
  const sk::PackedMatrix P = sk::PackedMatrix::pack(w, 1, 2);
  const float x[2] = {1.00390625f, 1.01171875f};  // ties: to 1 and 1 + 2^-6
  float y = 0.0f;
  for_each_target([&] {
    sk::gemm(x, P.panels(), nullptr, &y, 1, sk::Products::kBF16);
    REQUIRE(y == 1.0f + 1.015625f);
  });
  // Normal-range random inputs: both paths give the same bits (products are
  // exact, odd then even added in the same order); only bf16 denormals,
  // which vdpbf16ps flushes, could differ.
  if (!sk::testing::bf16_dot_active()) return;
  Rng rng;
  const size_t m = 9, k = 70, n = 67;
  Buf W(n * k), X(m * k);
  rng.fill(W, n * k);
  rng.fill(X, m * k);
  const sk::PackedMatrix Q = sk::PackedMatrix::pack(W.data(), n, k);
  Buf Y1(m * n), Y0(m * n);
  sk::gemm(X.data(), Q.panels(), nullptr, Y1.data(), m, sk::Products::kBF16);
  sk::testing::use_bf16_dot(false);
  sk::gemm(X.data(), Q.panels(), nullptr, Y0.data(), m, sk::Products::kBF16);
  sk::testing::use_bf16_dot(true);
  size_t same = 0;
  for (size_t i = 0; i < m * n; ++i) same += Y1[i] == Y0[i];
  INFO(same << " of " << m * n << " identical");
  CHECK(same == m * n);
}

TEST_CASE("kernels: bf16 products without vdpbf16ps: the f32-panel form equals the pairs form and vdpbf16ps",
          "[kernels]") {
  // W holds bf16 values exactly. A PackedMatrix of the f32 copy takes the
  // pairs emulation, one of the bf16 copy the f32-panel form, of_pairs
  // widens its pairs to that form: all three (and vdpbf16ps, where the CPU
  // has it) give the same bits, on every target, for even and odd k.
  Rng rng;
  struct Shape {
    size_t m, k, n;
  };
  for (const Shape s : {Shape{1, 1, 1}, Shape{7, 5, 70}, Shape{13, 128, 64}, Shape{6, 129, 130}, Shape{50, 512, 128}}) {
    INFO("m = " << s.m << " k = " << s.k << " n = " << s.n);
    Buf W(s.n * s.k), X(s.m * s.k), bias(s.n), B(s.k * s.n);
    rng.fill(W, s.n * s.k);
    rng.fill(X, s.m * s.k, -3.0f, 3.0f);
    rng.fill(bias, s.n);
    X[0] = 1e-39f;  // a denormal activation: read as zero by every form
    std::vector<sk::bf16> Wb(s.n * s.k);
    for (size_t i = 0; i < s.n * s.k; ++i) {
      Wb[i] = sk::f32_to_bf16(W[i]);
      W[i] = sk::bf16_to_f32(Wb[i]);
    }
    for (size_t j = 0; j < s.n; ++j)
      for (size_t p = 0; p < s.k; ++p) B[p * s.n + j] = W[j * s.k + p];
    const sk::PackedMatrix P32 = sk::PackedMatrix::pack(W.data(), s.n, s.k);
    const sk::PackedMatrix P16 = sk::PackedMatrix::pack(Wb.data(), s.n, s.k);
    std::vector<sk::bf16> pairs(sk::pairs_elems(s.n, s.k));
    sk::pack_pairs_t(B.data(), s.k, s.n, pairs.data());
    std::vector<float> first;
    for_each_target([&] {
      for (int dot = 0; dot <= (sk::testing::bf16_dot_active() ? 1 : 0); ++dot) {
        sk::testing::use_bf16_dot(dot != 0);
        Buf Y0(s.m * s.n), Y1(s.m * s.n), Y2(s.m * s.n);
        sk::gemm(X.data(), P32.panels(), bias.data(), Y0.data(), s.m, sk::Products::kBF16);
        sk::gemm(X.data(), P16.panels(), bias.data(), Y1.data(), s.m, sk::Products::kBF16);
        sk::gemm(X.data(), sk::Panels::of_pairs(pairs.data(), s.n, s.k), bias.data(), Y2.data(), s.m, sk::Products::kBF16);
        INFO(sk::simd_target() << " dot " << dot);
        REQUIRE(std::memcmp(Y0.data(), Y1.data(), s.m * s.n * sizeof(float)) == 0);
        REQUIRE(std::memcmp(Y0.data(), Y2.data(), s.m * s.n * sizeof(float)) == 0);
        if (first.empty()) first.assign(Y0.data(), Y0.data() + s.m * s.n);
        REQUIRE(std::memcmp(first.data(), Y0.data(), s.m * s.n * sizeof(float)) == 0);
      }
      sk::testing::use_bf16_dot(true);
    });
  }
}

TEST_CASE("kernels: pack_pairs_t gives PackedMatrix::pairs() of B^T, and of_pairs equals the matrix in gemm",
          "[kernels]") {
  Rng rng;
  struct Shape {
    size_t m, k, n;
  };
  for (const Shape s : {Shape{1, 1, 1}, Shape{3, 2, 17}, Shape{5, 7, 64}, Shape{16, 128, 256}, Shape{9, 256, 128},
                        Shape{50, 64, 128}, Shape{4, 33, 65}, Shape{2, 0, 3}}) {
    INFO("m = " << s.m << " k = " << s.k << " n = " << s.n);
    Buf W(s.n * s.k + 1), B(s.k * s.n + 1), X(s.m * s.k + 1);
    rng.fill(W, s.n * s.k);
    rng.fill(X, s.m * s.k, -3.0f, 3.0f);
    for (size_t j = 0; j < s.n; ++j)
      for (size_t p = 0; p < s.k; ++p) B[p * s.n + j] = W[j * s.k + p];
    const sk::PackedMatrix P = sk::PackedMatrix::pack(W.data(), s.n, s.k);
    const size_t e = sk::pairs_elems(s.n, s.k);
    std::vector<sk::bf16> pairs(e + 1, sk::bf16{0x7777});
    sk::pack_pairs_t(B.data(), s.k, s.n, pairs.data());
    REQUIRE(pairs[e].bits == 0x7777);  // nothing past pairs_elems
    REQUIRE(std::memcmp(pairs.data(), P.pairs(), e * sizeof(sk::bf16)) == 0);
    // NaN, infinities, ties and denormals round as f32_to_bf16, on every target
    Buf Ws(s.n * s.k + 1), Bs(s.k * s.n + 1);
    const float special[] = {std::nanf(""), -std::nanf(""), HUGE_VALF, -HUGE_VALF, 1.00390625f, 1.01171875f,
                             -1.00390625f, 1e-40f, -0.0f, 3.4e38f};
    for (size_t i = 0; i < s.n * s.k; ++i) Ws[i] = i % 3 == 0 ? special[(i / 3) % 10] : W[i];
    for (size_t j = 0; j < s.n; ++j)
      for (size_t p = 0; p < s.k; ++p) Bs[p * s.n + j] = Ws[j * s.k + p];
    const sk::PackedMatrix Ps = sk::PackedMatrix::pack(Ws.data(), s.n, s.k);
    for_each_target([&] {
      std::vector<sk::bf16> ps(e + 1, sk::bf16{0x7777});
      sk::pack_pairs_t(Bs.data(), s.k, s.n, ps.data());
      REQUIRE(ps[e].bits == 0x7777);
      REQUIRE(std::memcmp(ps.data(), Ps.pairs(), e * sizeof(sk::bf16)) == 0);
    });
    for_each_target([&] {
      for (int dot = 1; dot >= 0; --dot) {
        sk::testing::use_bf16_dot(dot != 0);
        INFO("dot " << dot);
        Buf Y0(s.m * s.n + 1, 7.0f), Y1(s.m * s.n + 1, 7.0f);
        sk::gemm(X.data(), P.panels(), nullptr, Y0.data(), s.m, sk::Products::kBF16);
        sk::gemm(X.data(), sk::Panels::of_pairs(pairs.data(), s.n, s.k), nullptr, Y1.data(), s.m, sk::Products::kBF16);
        REQUIRE(std::memcmp(Y0.data(), Y1.data(), (s.m * s.n + 1) * sizeof(float)) == 0);
      }
      sk::testing::use_bf16_dot(true);
    });
  }
}

TEST_CASE("kernels: gather_dot over candidate rows, f32 and bf16", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t d : test_sizes()) {
      if (d > 512) continue;
      for (size_t n_ids : {0, 1, 3, 4, 7, 8, 9, 17}) {
        INFO("d = " << d << " n_ids = " << n_ids);
        const size_t n_rows = 40;
        Buf q(d), K(n_rows * d), logits(n_ids), logits_ref(n_ids);
        rng.fill(q, d);
        rng.fill(K, n_rows * d);
        std::vector<uint32_t> ids(n_ids);
        for (size_t k = 0; k < n_ids; ++k) ids[k] = static_cast<uint32_t>(rng.gen() % n_rows);
        if (n_ids > 1) ids[1] = ids[0];  // repeated candidates are allowed
        const auto Kb = to_bf16(K, n_rows * d);
        const sk::bf16* pKb = Kb.data() + 1;
        sk::gather_dot(q.data(), K.data(), ids.data(), logits.data(), n_ids, n_rows, d);
        sk::ref::gather_dot(q.data(), K.data(), ids.data(), logits_ref.data(), n_ids, n_rows, d);
        for (size_t k = 0; k < n_ids; ++k) {
          // Tolerance: dot bound of that row.
          CHECK(std::fabs(logits[k] - logits_ref[k]) <=
                dot_tol(q.data(), K.data() + ids[k] * d, d));
        }
        sk::gather_dot(q.data(), pKb, ids.data(), logits.data(), n_ids, n_rows, d);
        sk::ref::gather_dot(q.data(), pKb, ids.data(), logits_ref.data(), n_ids, n_rows, d);
        for (size_t k = 0; k < n_ids; ++k) {
          CHECK(std::fabs(logits[k] - logits_ref[k]) <=
                dot_tol_bf16(q.data(), pKb + ids[k] * d, d));
        }
      }
    }
  });
}

TEST_CASE("kernels: softmax", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t n : test_sizes()) {
      for (int variant = 0; variant < 3; ++variant) {
        INFO("n = " << n << " variant = " << variant);
        Buf x(n), x_ref(n);
        rng.fill(x, n, -30.0f, 30.0f);
        if (variant == 1) {  // large offset: stability needs the max shift
          for (size_t i = 0; i < n; ++i) x[i] += 1000.0f;
        }
        if (variant == 2) {  // masked entries
          for (size_t i = 0; i < n; i += 3) x[i] = -HUGE_VALF;
        }
        for (size_t i = 0; i < n; ++i) x_ref[i] = x[i];
        sk::softmax(x.data(), n);
        sk::ref::softmax(x_ref.data(), n);
        double total = 0.0;
        for (size_t i = 0; i < n; ++i) {
          // Tolerance: 1e-6 absolute + 1e-5 relative (exp 1-ulp, sum order).
          REQUIRE(std::fabs(x[i] - x_ref[i]) <= 1e-6f + 1e-5f * x_ref[i]);
          if (variant == 2 && i % 3 == 0 && n > 1) REQUIRE(x[i] == 0.0f);
          total += x[i];
        }
        if (n > 0 && !(variant == 2 && n == 1)) CHECK(std::fabs(total - 1.0) <= 1e-5);
      }
    }
    Buf all_masked(5, -HUGE_VALF);
    sk::softmax(all_masked.data(), 5);
    for (size_t i = 0; i < 5; ++i) CHECK(all_masked[i] == 0.0f);
  });
}

TEST_CASE("kernels: layer_norm (also in place)", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t n : test_sizes()) {
      INFO("n = " << n);
      Buf x(n), gamma(n), beta(n), out(n), out_ref(n);
      rng.fill(x, n, 2.0f, 4.0f);  // non-zero mean
      rng.fill(gamma, n, 0.5f, 1.5f);
      rng.fill(beta, n, -0.5f, 0.5f);
      sk::layer_norm(x.data(), gamma.data(), beta.data(), 1e-5f, out.data(), n);
      sk::ref::layer_norm(x.data(), gamma.data(), beta.data(), 1e-5f, out_ref.data(), n);
      for (size_t i = 0; i < n; ++i) {
        // Tolerance: 2e-5 absolute + 1e-5 relative (sum order, rsqrt).
        REQUIRE(std::fabs(out[i] - out_ref[i]) <= 2e-5f + 1e-5f * std::fabs(out_ref[i]));
      }
      sk::layer_norm(x.data(), gamma.data(), beta.data(), 1e-5f, x.data(), n);
      for (size_t i = 0; i < n; ++i) REQUIRE(x[i] == out[i]);
    }
  });
}

TEST_CASE("kernels: silu and exact (erf) gelu", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t n : test_sizes()) {
      INFO("n = " << n);
      Buf x(n), out(n), out_ref(n);
      rng.fill(x, n, -12.0f, 12.0f);
      if (n > 3) {
        x[0] = 0.0f;
        x[1] = -120.0f;
        x[2] = 120.0f;
        x[3] = -1e-20f;
      }
      sk::silu(x.data(), out.data(), n);
      sk::ref::silu(x.data(), out_ref.data(), n);
      for (size_t i = 0; i < n; ++i) {
        // Tolerance: 1e-6 absolute + 4e-6 relative (exp 1 ulp + divide).
        REQUIRE(std::fabs(out[i] - out_ref[i]) <= 1e-6f + 4e-6f * std::fabs(out_ref[i]));
      }
      sk::gelu(x.data(), out.data(), n);
      sk::ref::gelu(x.data(), out_ref.data(), n);
      for (size_t i = 0; i < n; ++i) {
        // Tolerance: the erf fit's error (<= 4e-7) times 0.5|x|, plus
        // rounding: 4e-7 (1 + |x|).
        REQUIRE(std::fabs(out[i] - out_ref[i]) <= 4e-7f * (1.0f + std::fabs(x[i])));
      }
      // In place.
      Buf y(n);
      for (size_t i = 0; i < n; ++i) y[i] = x[i];
      sk::gelu(y.data(), y.data(), n);
      for (size_t i = 0; i < n; ++i) REQUIRE(y[i] == out[i]);
    }
  });
}

TEST_CASE("kernels: add", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t n : test_sizes()) {
      INFO("n = " << n);
      Buf a(n), b(n), out(n), out_ref(n);
      rng.fill(a, n);
      rng.fill(b, n);
      sk::add(a.data(), b.data(), out.data(), n);
      sk::ref::add(a.data(), b.data(), out_ref.data(), n);
      for (size_t i = 0; i < n; ++i) REQUIRE(out[i] == out_ref[i]);  // exact
    }
  });
}

TEST_CASE("kernels: rope table values", "[kernels]") {
  const size_t max_pos = 400, d_head = 64, h = d_head / 2;
  std::vector<float> c(max_pos * h), s(max_pos * h);
  sk::rope_table(max_pos, d_head, c.data(), s.data());
  CHECK(c[0] == 1.0f);
  CHECK(s[0] == 0.0f);
  CHECK(std::fabs(s[1 * h + 0] - std::sin(1.0)) < 1e-7);
  // i = 1: inv_freq = 10000^(-2/64).
  const double f1 = std::pow(10000.0, -2.0 / 64.0);
  CHECK(std::fabs(c[399 * h + 1] - std::cos(399 * f1)) < 1e-7);
  CHECK(std::fabs(s[399 * h + 1] - std::sin(399 * f1)) < 1e-7);
}

TEST_CASE("kernels: rope_apply rotate-half pairs (i, i + d_head/2)", "[kernels]") {
  Rng rng;
  const size_t max_pos = 400;
  for_each_target([&] {
    std::vector<size_t> d_heads;
    for (size_t h = 0; h <= 33; ++h) d_heads.push_back(2 * h);
    for (size_t dh : {16, 32, 64, 128}) d_heads.push_back(dh);
    for (size_t d_head : d_heads) {
      const size_t h = d_head / 2;
      std::vector<float> c(max_pos * h), s(max_pos * h);
      sk::rope_table(max_pos, d_head, c.data(), s.data());
      for (size_t n_heads : {1, 3, 8}) {
        for (size_t pos : {0, 1, 17, 399}) {
          INFO("d_head = " << d_head << " heads = " << n_heads << " pos = " << pos);
          const size_t n = n_heads * d_head;
          Buf x(n), x_ref(n);
          rng.fill(x, n);
          for (size_t i = 0; i < n; ++i) x_ref[i] = x[i];
          sk::rope_apply(x.data(), n_heads, d_head, c.data(), s.data(), pos);
          sk::ref::rope_apply(x_ref.data(), n_heads, d_head, c.data(), s.data(), pos);
          for (size_t i = 0; i < n; ++i) {
            // Tolerance: 4 eps (|x| <= 1, |cos|, |sin| <= 1): FMA vs mul+sub.
            REQUIRE(std::fabs(x[i] - x_ref[i]) <= 4 * kEps);
          }
        }
      }
    }
  });
  // Layout check: d_head = 4, pos = 1, only x[0] = 1: pair (0, 2) rotates.
  std::vector<float> c(2 * 2), s(2 * 2);
  sk::rope_table(2, 4, c.data(), s.data());
  float x[4] = {1, 0, 0, 0};
  sk::rope_apply(x, 1, 4, c.data(), s.data(), 1);
  CHECK(std::fabs(x[0] - std::cos(1.0)) < 1e-6);
  CHECK(x[1] == 0.0f);
  CHECK(std::fabs(x[2] - std::sin(1.0)) < 1e-6);
  CHECK(x[3] == 0.0f);
}

TEST_CASE("kernels: sincos_features [sin(X B^T), cos(X B^T)] rows at a stride", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t n_freq : test_sizes()) {
      if (n_freq > 256) continue;
      for (size_t dim : {size_t{1}, size_t{3}, size_t{6}}) {
        for (size_t m : {size_t{0}, size_t{1}, size_t{5}}) {
          INFO("n_freq = " << n_freq << " dim = " << dim << " m = " << m);
          const size_t stride = 2 * n_freq + 3;  // a gap after each row, left alone
          Buf Bt(dim * n_freq + 1), X(m * dim + 1), out(m * stride + 1, 7.0f), ref(m * stride + 1, 7.0f);
          rng.fill(Bt, dim * n_freq, -15.0f, 15.0f);  // |t| up to 90, as 2 pi sigma = 12.6 gives
          rng.fill(X, m * dim);
          // unaligned: one float in
          sk::sincos_features(Bt.data() + 1, dim, n_freq, X.data() + 1, m, out.data() + 1, stride);
          sk::ref::sincos_features(Bt.data() + 1, dim, n_freq, X.data() + 1, m, ref.data() + 1, stride);
          for (size_t i = 0; i < m * stride + 1; ++i) {
            const size_t c = (i + stride - 1) % stride;  // column within the row (i = 0: outside)
            if (i == 0 || c >= 2 * n_freq) {
              REQUIRE(out[i] == 7.0f);
              continue;
            }
            // t is the same sum on both sides; Highway's sin / cos are within a
            // few ulp plus its range reduction's error, which grows with |t|
            const size_t row = (i - 1) / stride, f = c % n_freq;
            double mag = 0.0;
            for (size_t q = 0; q < dim; ++q) mag += std::fabs(X[1 + row * dim + q] * Bt[1 + q * n_freq + f]);
            REQUIRE(std::fabs(out[i] - ref[i]) <= 1e-6 + 4 * kEps * mag);
          }
        }
      }
    }
  });
}

TEST_CASE("kernels: sage_mean over CSR neighbours", "[kernels]") {
  Rng rng;
  for_each_target([&] {
    for (size_t w : test_sizes()) {
      if (w > 512) continue;
      INFO("w = " << w);
      const size_t n_rows = 23;
      std::vector<uint32_t> offsets{0}, indices;
      for (size_t i = 0; i < n_rows; ++i) {
        const size_t deg = (i % 5 == 0) ? 0 : rng.gen() % 7;  // isolated rows
        for (size_t e = 0; e < deg; ++e) indices.push_back(rng.gen() % n_rows);
        offsets.push_back(static_cast<uint32_t>(indices.size()));
      }
      Buf X(n_rows * w), out(n_rows * w, 7.0f), out_ref(n_rows * w);
      rng.fill(X, n_rows * w);
      sk::sage_mean(X.data(), offsets.data(), indices.data(), out.data(), n_rows, w);
      sk::ref::sage_mean(X.data(), offsets.data(), indices.data(), out_ref.data(), n_rows, w);
      for (size_t i = 0; i < n_rows * w; ++i) {
        // Same summation order in both: expected bit-identical; 1e-6 slack.
        REQUIRE(std::fabs(out[i] - out_ref[i]) <= 1e-6f);
      }
      for (size_t c = 0; c < w; ++c) REQUIRE(out[c] == 0.0f);  // row 0 isolated
    }
  });
}

// Declared last: Catch runs test cases in declaration order.
TEST_CASE("kernels: report tested SIMD targets", "[kernels]") {
  for_each_target([] {});
  std::string list;
  for (const std::string& t : tested_targets()) list += t + " ";
  WARN("SIMD targets tested: " << list << "(dispatch default: " << sk::simd_target() << ")");
  std::printf("seamgen kernels: SIMD targets tested: %s\n", list.c_str());
  CHECK(tested_targets().size() == sk::testing::supported_targets().size());
}

TEST_CASE("kernels: pack_lazy makes the same layouts on first read, once, from any thread", "[kernels]") {
  Rng rng;
  struct Shape {
    size_t n, k;
  };
  for (const Shape s : {Shape{1, 1}, Shape{17, 33}, Shape{64, 128}, Shape{130, 70}}) {
    INFO("n = " << s.n << " k = " << s.k);
    Buf W(s.n * s.k);
    rng.fill(W, s.n * s.k);
    const std::vector<sk::bf16> Wb = to_bf16(W, s.n * s.k);
    const size_t f32_bytes = (s.n + 63) / 64 * s.k * 64 * sizeof(float);
    for (int src = 0; src < 2; ++src) {
      const sk::PackedMatrix E = src ? sk::PackedMatrix::pack(Wb.data() + 1, s.n, s.k) : sk::PackedMatrix::pack(W.data(), s.n, s.k);
      sk::PackedMatrix L = src ? sk::PackedMatrix::pack_lazy(Wb.data() + 1, s.n, s.k)
                               : sk::PackedMatrix::pack_lazy(W.data(), s.n, s.k);
      CHECK(L.is_bf16() == E.is_bf16());
      CHECK(L.bytes() == 0);  // nothing made yet
      // Eight threads read f32() at once: one packing, one pointer.
      std::vector<const float*> seen(8, nullptr);
      std::vector<std::thread> ts;
      for (int t = 0; t < 8; ++t) ts.emplace_back([&, t] { seen[t] = L.f32(); });
      for (auto& t : ts) t.join();
      for (const float* p : seen) CHECK(p == seen[0]);
      CHECK(L.bytes() == f32_bytes);
      CHECK(std::memcmp(L.f32(), E.f32(), f32_bytes) == 0);
      if (src) {
        REQUIRE(L.b16() != nullptr);
        CHECK(std::memcmp(L.b16(), E.b16(), f32_bytes / 2) == 0);
      } else {
        CHECK(L.b16() == nullptr);
      }
      const size_t pe = sk::pairs_elems(s.n, s.k);
      REQUIRE(L.pairs() != nullptr);
      if (E.pairs()) CHECK(std::memcmp(L.pairs(), E.pairs(), pe * sizeof(sk::bf16)) == 0);
      // Moved, it keeps what it made and still makes the rest.
      const float* f = L.f32();
      sk::PackedMatrix M = std::move(L);
      CHECK(M.f32() == f);
      Buf x(s.k), y1(s.n), y2(s.n);
      rng.fill(x, s.k);
      sk::gemv(E.panels(), x.data(), nullptr, y1.data());
      sk::gemv(M.panels(), x.data(), nullptr, y2.data());
      for (size_t i = 0; i < s.n; ++i) CHECK(y1[i] == y2[i]);
    }
  }
}

TEST_CASE("kernels: Panels of a lazy PackedMatrix make only the layout a product reads", "[kernels]") {
  // A decoder step (gemv) makes b16() of a bf16 source, f32() of an f32
  // one; gemm with f32 products f32(); bf16 products without vdpbf16ps
  // f32() of a bf16 source, pairs() of an f32 one; with vdpbf16ps pairs().
  Rng rng;
  const size_t n = 70, k = 33, m = 5;
  Buf W(n * k), x(k), X(m * k), y(n), Y(m * n);
  rng.fill(W, n * k);
  rng.fill(x, k);
  rng.fill(X, m * k);
  const std::vector<sk::bf16> Wb = to_bf16(W, n * k);
  const size_t f32_bytes = (n + 63) / 64 * k * 64 * sizeof(float);
  const size_t b16_bytes = f32_bytes / 2, pairs_bytes = sk::pairs_elems(n, k) * sizeof(sk::bf16);
  const bool dot = sk::testing::bf16_dot_active();
  for (int src = 0; src < 2; ++src) {
    INFO((src ? "bf16 source" : "f32 source"));
    auto lazy = [&] {
      return src ? sk::PackedMatrix::pack_lazy(Wb.data() + 1, n, k) : sk::PackedMatrix::pack_lazy(W.data(), n, k);
    };
    const sk::PackedMatrix A = lazy(), B = lazy(), C = lazy();
    const sk::Panels v = A.panels();
    CHECK(v.n == n);
    CHECK(v.k == k);
    CHECK(v.f32 == nullptr);
    CHECK(v.pairs == nullptr);
    CHECK(v.packed == &A);
    CHECK(A.bytes() == 0);  // a view makes nothing
    sk::gemv(v, x.data(), nullptr, y.data());
    CHECK(A.bytes() == (src ? b16_bytes : f32_bytes));
    sk::gemm(X.data(), B.panels(), nullptr, Y.data(), m);
    CHECK(B.bytes() == f32_bytes);
    sk::gemm(X.data(), C.panels(), nullptr, Y.data(), m, sk::Products::kBF16);
    CHECK(C.bytes() == (src && !dot ? f32_bytes : pairs_bytes));
  }
}
