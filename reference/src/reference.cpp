// Exact reference for the box family (see isect/reference.h and docs/reference.md).
//
// Representation: every float is a multiple of 2^-149, so f·2^149 is an integer. Positions,
// differences and directions are held as such integers (mpz, "scale S"), and a ray parameter is a
// fraction N/D of two of them with D > 0. Comparing parameters is then a cross-multiplication of
// integers — no gcd, no division. A rational is built and rounded (MPFR) only for reported values.
#include "isect/reference.h"

#include <mpfr.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace isect::ref {
namespace {

constexpr int kScaleExp = 149;  // 2^-149 is the smallest positive float

mpz_class fixed(float f) {
  mpz_class z;
  // Exact: a float times a power of two is a double with the same significand, and it is an integer.
  mpz_set_d(z.get_mpz_t(), std::ldexp(static_cast<double>(f), kScaleExp));
  return z;
}

mpz_class scale_one() {
  mpz_class s;
  mpz_ui_pow_ui(s.get_mpz_t(), 2, kScaleExp);
  return s;
}

const mpz_class& kS() {
  static const mpz_class s = scale_one();
  return s;
}

/// A ray parameter n/d, d > 0.
struct Frac {
  mpz_class n, d;
};

int cmp(const Frac& a, const Frac& b) {
  // Scratch integers reused across calls: the comparison is the hot path and GMP allocation dominates.
  thread_local mpz_class l, r;
  mpz_mul(l.get_mpz_t(), a.n.get_mpz_t(), b.d.get_mpz_t());
  mpz_mul(r.get_mpz_t(), b.n.get_mpz_t(), a.d.get_mpz_t());
  return mpz_cmp(l.get_mpz_t(), r.get_mpz_t());
}

Frac from_float(float t) { return {fixed(t), kS()}; }

/// n / d with d ≠ 0 of either sign, as a Frac with positive denominator.
Frac make_frac(mpz_class n, mpz_class d) {
  if (sgn(d) < 0) {
    n = -n;
    d = -d;
  }
  return {std::move(n), std::move(d)};
}

float round_ratio(const mpz_class& n, const mpz_class& d) {
  mpq_class q(n, d);
  q.canonicalize();
  return round_nearest(q);
}

float round_frac(const Frac& f) { return round_ratio(f.n, f.d); }

/// One slab's contribution: unconstrained, empty, or the parameter interval [enter, exit].
struct Slab {
  enum Kind { kFree, kEmpty, kInterval } kind = kFree;
  Frac enter, exit;
  int sign = 0;  // sign of the slab's rate of change along the ray (entered through the low side when > 0)
};

/// The closed segment against the intersection of three slabs.
struct Clip {
  bool hit = false;
  bool touching = false;
  int entry_axis = -1;
  int entry_sign = 0;
  Frac enter, exit;  // max(tnear, t_enter), min(tfar, t_exit)
};

Clip clip(const Ray& r, const Slab (&slabs)[3]) {
  Clip c;
  for (const Slab& s : slabs)
    if (s.kind == Slab::kEmpty) return c;
  Frac t_enter, t_exit;
  bool has_enter = false, has_exit = false;
  int axis = -1, sign = 0;
  for (int a = 0; a < 3; ++a) {
    const Slab& s = slabs[a];
    if (s.kind != Slab::kInterval) continue;
    // Strictly greater: ties keep the lowest axis.
    if (!has_enter || cmp(s.enter, t_enter) > 0) {
      t_enter = s.enter;
      axis = a;
      sign = s.sign;
      has_enter = true;
    }
    if (!has_exit || cmp(s.exit, t_exit) < 0) {
      t_exit = s.exit;
      has_exit = true;
    }
  }
  const Frac tnear = from_float(r.tnear);
  const Frac tfar = from_float(r.tfar);
  if (has_enter && cmp(t_enter, tnear) >= 0) {
    c.enter = t_enter;
    c.entry_axis = axis;
    c.entry_sign = sign;
  } else {
    c.enter = tnear;
  }
  c.exit = (has_exit && cmp(t_exit, tfar) < 0) ? t_exit : tfar;
  const int order = cmp(c.enter, c.exit);
  c.hit = order <= 0;
  c.touching = order == 0;
  return c;
}

glm::vec3 canonical(const glm::vec3& d) { return {canonical_dir(d.x), canonical_dir(d.y), canonical_dir(d.z)}; }

/// Slabs of the axis-aligned box lo ≤ p ≤ hi for the ray o + t·d (d canonical).
void box_slabs(const glm::vec3& o, const glm::vec3& d, const glm::vec3& lo, const glm::vec3& hi, Slab (&s)[3]) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      s[a].kind = (lo[a] <= o[a] && o[a] <= hi[a]) ? Slab::kFree : Slab::kEmpty;
      continue;
    }
    const mpz_class fo = fixed(o[a]);
    const mpz_class fd = fixed(d[a]);
    const Frac t_lo = make_frac(fixed(lo[a]) - fo, fd);
    const Frac t_hi = make_frac(fixed(hi[a]) - fo, fd);
    s[a].kind = Slab::kInterval;
    s[a].sign = d[a] > 0.0f ? 1 : -1;
    s[a].enter = d[a] > 0.0f ? t_lo : t_hi;
    s[a].exit = d[a] > 0.0f ? t_hi : t_lo;
  }
}

ExactHit finish(const Clip& c) {
  ExactHit h;
  if (!c.hit) return h;
  h.status = kHit;
  h.t = round_frac(c.enter);
  h.t_exit = round_frac(c.exit);
  h.touching = c.touching;
  h.entry_axis = c.entry_axis;
  return h;
}

/// RAII for one MPFR number.
struct MpfrNumber {
  mpfr_t x;
  explicit MpfrNumber(mpfr_prec_t prec) { mpfr_init2(x, prec); }
  ~MpfrNumber() { mpfr_clear(x); }
  MpfrNumber(const MpfrNumber&) = delete;
  MpfrNumber& operator=(const MpfrNumber&) = delete;
};

/// Position on the ordered line of floats; ±0 → 0.
std::int64_t float_position(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  const std::int64_t magnitude = bits & 0x7fffffffu;
  return (bits >> 31) ? -magnitude : magnitude;
}

}  // namespace

mpq_class exact(float f) {
  mpq_class q;
  mpq_set_d(q.get_mpq_t(), static_cast<double>(f));  // exact: every float is a double
  return q;
}

float round_nearest(const mpq_class& q) {
  // Round to odd at 64 bits, then to nearest at 24: a value rounded to odd with at least two more
  // bits than the target rounds to nearest exactly as the true value would (no double-rounding
  // error), and MPFR's default exponent range is far wider than float's, so the first step never
  // underflows; mpfr_get_flt then rounds once into float's normal or subnormal range.
  constexpr mpfr_prec_t kWide = 64;
  MpfrNumber x(kWide);
  const int ternary = mpfr_set_q(x.x, q.get_mpq_t(), MPFR_RNDZ);
  if (ternary != 0 && mpfr_min_prec(x.x) < kWide) {
    // Truncated and the last bit is 0: step one ulp away from zero to make it 1 (odd).
    if (mpfr_sgn(x.x) > 0) mpfr_nextabove(x.x);
    else mpfr_nextbelow(x.x);
  }
  return mpfr_get_flt(x.x, MPFR_RNDN);
}

std::int64_t ulp_diff(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return kUlpNan;
  return float_position(a) - float_position(b);
}

ExactHit box(const Ray& r, const Box& b) {
  ExactHit h;
  if (!is_valid(r)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(b)) return h;
  const glm::vec3 d = canonical(r.dir);
  Slab s[3];
  box_slabs(r.org, d, b.lo, b.hi, s);
  const Clip c = clip(r, s);
  h = finish(c);
  if (!c.hit || c.entry_axis < 0) return h;
  const int a = c.entry_axis;
  h.ng[a] = c.entry_sign > 0 ? -1.0f : 1.0f;
  // (p − lo)/(hi − lo) at p = o + (N/D)·d: ((o − lo)·D + N·d) / (D·(hi − lo)), all at scale S.
  float uv[2];
  for (int k = 0; k < 2; ++k) {
    const int ax = (a + 1 + k) % 3;
    if (b.hi[ax] == b.lo[ax]) {
      uv[k] = 0.0f;
      continue;
    }
    const mpz_class num = (fixed(r.org[ax]) - fixed(b.lo[ax])) * c.enter.d + c.enter.n * fixed(d[ax]);
    const mpz_class den = c.enter.d * (fixed(b.hi[ax]) - fixed(b.lo[ax]));
    uv[k] = round_ratio(num, den);
  }
  h.u = uv[0];
  h.v = uv[1];
  return h;
}

ExactHit obb(const Ray& r, const Obb& b) {
  ExactHit h;
  if (!is_valid(r)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(b)) return h;
  const glm::vec3 d = canonical(r.dir);
  // Slab i in its own coordinate: s_i(t) = s0_i + t·k_i, |s_i| ≤ h_i; s0, k, h at scale S².
  mpz_class s0[3], k[3], hs[3];
  mpz_class oc[3], fd[3];
  for (int j = 0; j < 3; ++j) {
    oc[j] = fixed(r.org[j]) - fixed(b.center[j]);
    fd[j] = fixed(d[j]);
  }
  Slab s[3];
  for (int i = 0; i < 3; ++i) {
    const glm::vec3 ax = b.axes[i];
    s0[i] = fixed(ax.x) * oc[0] + fixed(ax.y) * oc[1] + fixed(ax.z) * oc[2];
    k[i] = fixed(ax.x) * fd[0] + fixed(ax.y) * fd[1] + fixed(ax.z) * fd[2];
    hs[i] = fixed(b.half[i]) * kS();
    const int ks = sgn(k[i]);
    if (ks == 0) {
      s[i].kind = (abs(s0[i]) <= hs[i]) ? Slab::kFree : Slab::kEmpty;
      continue;
    }
    const Frac t_minus = make_frac(-hs[i] - s0[i], k[i]);
    const Frac t_plus = make_frac(hs[i] - s0[i], k[i]);
    s[i].kind = Slab::kInterval;
    s[i].sign = ks;
    s[i].enter = ks > 0 ? t_minus : t_plus;
    s[i].exit = ks > 0 ? t_plus : t_minus;
  }
  const Clip c = clip(r, s);
  h = finish(c);
  if (!c.hit || c.entry_axis < 0) return h;
  const int i = c.entry_axis;
  h.ng = c.entry_sign > 0 ? -b.axes[i] : b.axes[i];
  // (s_j(t) + h_j) / (2 h_j) at t = N/D: (s0_j·D + N·k_j + h_j·D) / (2·h_j·D).
  float uv[2];
  for (int m = 0; m < 2; ++m) {
    const int j = (i + 1 + m) % 3;
    if (sgn(hs[j]) == 0) {
      uv[m] = 0.0f;
      continue;
    }
    const mpz_class num = s0[j] * c.enter.d + c.enter.n * k[j] + hs[j] * c.enter.d;
    const mpz_class den = 2 * hs[j] * c.enter.d;
    uv[m] = round_ratio(num, den);
  }
  h.u = uv[0];
  h.v = uv[1];
  return h;
}

namespace {

/// One axis of a grid during the exact DDA.
struct GridAxis {
  const Grid* g;
  int a;
  int n;
  float o, d;
  mpz_class fo, fd;  // o and d at scale S

  float boundary(int i) const { return grid_boundary(*g, a, i); }

  /// Compares the coordinate o + t·d at t = f with the float value b: sign(x − b).
  int compare_at(const Frac& f, float b) const {
    // x − b = ((o − b)·D + N·d) / D with D > 0.
    thread_local mpz_class v, w;
    v = fo - fixed(b);
    mpz_mul(v.get_mpz_t(), v.get_mpz_t(), f.d.get_mpz_t());
    mpz_mul(w.get_mpz_t(), f.n.get_mpz_t(), fd.get_mpz_t());
    mpz_add(v.get_mpz_t(), v.get_mpz_t(), w.get_mpz_t());
    return sgn(v);
  }

  /// Column holding coordinate x (given as a predicate "b_i ≤ x" or "x ≤ b_i" on boundary index).
  /// Travel upward or standing still: max i ≤ n−1 with b_i ≤ x. Downward: min i with x ≤ b_{i+1}.
  template <class LeX, class XLe>
  int column(LeX b_le_x, XLe x_le_b) const {
    if (d < 0.0f) {
      int lo = 0, hi = n - 1;  // x ≤ b_n always holds
      while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (x_le_b(mid + 1)) hi = mid;
        else lo = mid + 1;
      }
      return lo;
    }
    int lo = 0, hi = n - 1;  // b_0 ≤ x always holds
    while (lo < hi) {
      const int mid = lo + (hi - lo + 1) / 2;
      if (b_le_x(mid)) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  int column_at(const Frac& t) const {
    if (d == 0.0f) return column([&](int i) { return boundary(i) <= o; }, [&](int i) { return o <= boundary(i); });
    return column([&](int i) { return compare_at(t, boundary(i)) >= 0; },
                  [&](int i) { return compare_at(t, boundary(i)) <= 0; });
  }

  /// Column after the coordinate has reached the boundary value b exactly.
  int column_at_value(float b) const {
    return column([&](int i) { return boundary(i) <= b; }, [&](int i) { return b <= boundary(i); });
  }

  /// Index of the boundary that ends column i in the direction of travel, or −1 if none.
  int exit_boundary(int i) const {
    if (d > 0.0f) return i + 1 < n ? i + 1 : -1;
    if (d < 0.0f) return i > 0 ? i : -1;
    return -1;
  }

  Frac crossing(int boundary_index) const { return make_frac(fixed(boundary(boundary_index)) - fo, fd); }
};

}  // namespace

std::vector<ExactCell> grid_cells(const Ray& r, const Grid& g) {
  std::vector<ExactCell> out;
  if (!is_valid(r) || is_degenerate(g)) return out;
  const glm::vec3 d = canonical(r.dir);
  Slab s[3];
  box_slabs(r.org, d, g.lo, g.hi, s);
  const Clip c = clip(r, s);
  if (!c.hit) return out;

  GridAxis ax[3];
  int col[3];
  int next_b[3];
  Frac next_t[3];
  for (int a = 0; a < 3; ++a) {
    ax[a].g = &g;
    ax[a].a = a;
    ax[a].n = g.cells[a];
    ax[a].o = r.org[a];
    ax[a].d = d[a];
    ax[a].fo = fixed(r.org[a]);
    ax[a].fd = fixed(d[a]);
    col[a] = ax[a].column_at(c.enter);
    next_b[a] = ax[a].exit_boundary(col[a]);
    if (next_b[a] >= 0) next_t[a] = ax[a].crossing(next_b[a]);
  }
  auto cell_id = [&] {
    const std::int64_t id = col[0] + static_cast<std::int64_t>(g.cells[0]) * (col[1] + static_cast<std::int64_t>(g.cells[1]) * col[2]);
    return static_cast<std::int32_t>(id);
  };

  Frac t_cur = c.enter;
  float t_cur_rounded = round_frac(t_cur);
  for (;;) {
    // The earliest crossing among the axes; every axis crossing at exactly that t steps.
    int first = -1;
    for (int a = 0; a < 3; ++a)
      if (next_b[a] >= 0 && (first < 0 || cmp(next_t[a], next_t[first]) < 0)) first = a;
    ExactCell cell;
    cell.cell = cell_id();
    cell.t_enter = t_cur_rounded;
    if (first < 0 || cmp(next_t[first], c.exit) > 0) {
      // The segment ends inside this cell (closed at its end).
      cell.t_exit = round_frac(c.exit);
      cell.zero_length = cmp(t_cur, c.exit) == 0;
      out.push_back(cell);
      return out;
    }
    const Frac t_next = next_t[first];
    // Only non-monotone boundaries (about 2^22 or more cells on an axis) can stall the walk.
    if (cmp(t_next, t_cur) <= 0)
      throw std::invalid_argument("isect::ref::grid_cells: grid boundaries are not increasing (too many cells on an axis)");
    const float t_next_rounded = round_frac(t_next);
    cell.t_exit = t_next_rounded;
    cell.zero_length = false;  // t_next > t_cur strictly: the column was chosen so the boundary lies ahead
    out.push_back(cell);
    bool stepped[3] = {false, false, false};
    for (int a = 0; a < 3; ++a)
      if (next_b[a] >= 0 && cmp(next_t[a], t_next) == 0) stepped[a] = true;
    for (int a = 0; a < 3; ++a) {
      if (!stepped[a]) continue;
      col[a] = ax[a].column_at_value(ax[a].boundary(next_b[a]));
      next_b[a] = ax[a].exit_boundary(col[a]);
      if (next_b[a] >= 0) next_t[a] = ax[a].crossing(next_b[a]);
    }
    t_cur = t_next;
    t_cur_rounded = t_next_rounded;
  }
}

}  // namespace isect::ref
