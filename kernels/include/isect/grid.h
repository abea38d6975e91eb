// isect/grid.h — `grid.dda`: Amanatides & Woo 1987, "A Fast Voxel Traversal Algorithm for Ray Tracing",
// over an nx×ny×nz uniform grid, K rays at a time (every lane steps its own ray; a packet runs until
// its last lane leaves the grid).
//
// What is visited (docs/box.md). The segment [tnear, tfar] clipped to the closed grid box is cut
// into pieces by the cell boundaries b_i = grid_boundary(g, a, i). Cells are half-open in the
// direction of travel: along axis a a point x is in column i when b_i ≤ x < b_{i+1} for d_a ≥ 0 or
// d_a = ±0, and b_i < x ≤ b_{i+1} for d_a < 0; points on the outer boundary belong to the outermost
// column. Every cell with a non-empty piece is reported once, in order of t, with its entry and exit
// t (a piece can be a single point: t_enter = t_exit). When the ray crosses two or three boundaries
// at the same t (through a cell edge or corner) all those axes step at once: the walk moves
// diagonally and never reports a cell the segment only touches at that edge. A zero direction
// component never steps.
//
// Float decisions. Boundary crossings are t = (b − o)·(1/d), recomputed from the boundary each step
// (no accumulated increments); ties are ties of those float values. The entry cell comes from the
// entry point o + t·d with one correction step against the boundaries. The exact reference makes
// the same walk in rationals; fuzz counts where the two differ. The grid box clip is the robust
// slab test (box.slab_robust), so a ray that touches the grid is never dropped before the walk.
//
// Normal: the outward normal of the face the piece is entered through (−step on the axis that
// stepped, lowest axis on ties; the grid box's entry face for the first cell; 0 when the segment
// starts inside). Identical bits at every width.
#pragma once

#include "isect/box.h"

namespace isect {

/// What the walk reads of a grid besides its box: per axis the cell count and the cell size
/// size = (hi − lo) / n rounded to float, as grid_boundary() computes it. Built once per grid.
struct GridBoundaries {
  float lo[3], hi[3], size[3];
  std::int32_t n[3];
};

inline GridBoundaries grid_boundaries(const Grid& g) {
  GridBoundaries gb{};
  for (int a = 0; a < 3; ++a) {
    gb.lo[a] = g.lo[a];
    gb.hi[a] = g.hi[a];
    gb.n[a] = g.cells[a];
    gb.size[a] = (g.hi[a] - g.lo[a]) / static_cast<float>(g.cells[a]);
  }
  return gb;
}

/// grid_boundary(g, a, i) for K indices at once, with the same two roundings (i·size, then
/// lo + that; no FMA), so the same bits as the scalar formula; lo for i ≤ 0 and hi for i ≥ n.
/// Computed rather than read from a table: a gather costs far more than these five operations.
template <int K>
ISECT_INLINE vfloat<K> grid_plane(const GridBoundaries& gb, int a, vint<K> i) {
  using F = vfloat<K>;
  using I = vint<K>;
  const F inner = F(gb.lo[a]) + to_float(i) * F(gb.size[a]);
  return select(i < I(1), F(gb.lo[a]), select(I(gb.n[a]) < i + I(1), F(gb.hi[a]), inner));
}

/// grid_plane(gb, a, i) and grid_plane(gb, a, i + 1) for i in [0, n − 1] (a cell index): the
/// same bits with the tests those indices cannot fail left out.
template <int K>
ISECT_INLINE void grid_cell_planes(const GridBoundaries& gb, int a, vint<K> i, vfloat<K>& below, vfloat<K>& above) {
  using F = vfloat<K>;
  using I = vint<K>;
  const I next = i + I(1);
  below = select(i < I(1), F(gb.lo[a]), F(gb.lo[a]) + to_float(i) * F(gb.size[a]));
  above = select(next == I(gb.n[a]), F(gb.hi[a]), F(gb.lo[a]) + to_float(next) * F(gb.size[a]));
}

/// One step of the walk for K lanes.
template <int K>
struct GridStep {
  vbool<K> active;     ///< lanes that report a cell this step
  vint<K> cell;        ///< x + nx·(y + ny·z)
  vfloat<K> t_enter, t_exit;
  vint<K> entry_axis;  ///< 0, 1, 2, or −1 when the segment starts inside the cell
  vfloat<K> ng[3];     ///< outward normal of the entry face (0 when entry_axis = −1)
};

/// The lanes whose walk reports at least one cell: those whose segment the robust clip to the grid
/// box accepts (grid_walk's first step is active exactly there). What the any query needs, without
/// the walk's set-up.
template <int K>
ISECT_INLINE vbool<K> grid_touched(const RayK<K>& r, const Grid& g) {
  const BoxRay<BoxRobust, K> pre = precompute_box<BoxRobust, K>(r);
  return box_test<BoxRobust, K>(pre, broadcast_box<K>(Box{g.lo, g.hi})).hit;
}

/// A walk after its set-up: the robust clip of the segment to the grid box (clip.hit are the lanes
/// that report at least one cell), and per axis the entry cell, the step (+1, −1, or 0 for a zero
/// direction component) and the t of the next boundary in the direction of travel (+inf when the
/// axis never steps).
template <int K>
struct GridStart {
  BoxRay<BoxRobust, K> pre;
  BoxTestResult<K> clip;
  vint<K> c[3], step[3];
  vfloat<K> t_next[3];
};

/// The set-up's first half: the clip.
template <int K>
ISECT_INLINE void grid_clip(const RayK<K>& r, const Grid& g, GridStart<K>& w) {
  w.pre = precompute_box<BoxRobust, K>(r);
  w.clip = box_test<BoxRobust, K>(w.pre, broadcast_box<K>(Box{g.lo, g.hi}));
}

/// The set-up's second half, for the lanes of clip.hit: the entry cell from the entry point
/// o + t·d, with one correction step against the float boundaries, and the first crossings.
template <int K>
ISECT_INLINE void grid_enter(const RayK<K>& r, const Grid& g, const GridBoundaries& gb, GridStart<K>& w) {
  using F = vfloat<K>;
  using I = vint<K>;
  const F zero(0.0f);
  const vbool<K> active = w.clip.hit;
  F x[3], plane[3];
  vbool<K> pos[3], neg[3];
  vbool<K> off = splat_mask<K>(false);
  // The guess's test (one correction step each way against the float boundaries: the guess is off
  // by at most one), for axis a with cell c and its two boundaries.
  const auto off_by_one = [&](int a, vint<K> c, F b_lo, F b_hi, vbool<K>& below, vbool<K>& above) ISECT_INLINE_LAMBDA {
    below = select(neg[a], x[a] <= b_lo, x[a] < b_lo) & (I(0) < c);
    above = select(neg[a], x[a] > b_hi, x[a] >= b_hi) & (c < I(gb.n[a] - 1));
  };
  for (int a = 0; a < 3; ++a) {
    const I last(gb.n[a] - 1);
    x[a] = r.org[a] + w.clip.t * w.pre.dir[a];
    // Initial guess, clamped in float first so NaN and huge values cannot reach the conversion.
    const F q = min(max((x[a] - F(g.lo[a])) / F(gb.size[a]), zero), to_float(last));
    w.c[a] = select(active, floor_to_int(q), I(0));
    pos[a] = w.pre.dir[a] > zero;
    neg[a] = w.pre.dir[a] < zero;
    F b_lo, b_hi;
    grid_cell_planes<K>(gb, a, w.c[a], b_lo, b_hi);
    vbool<K> below, above;
    off_by_one(a, w.c[a], b_lo, b_hi, below, above);
    // The next boundary in the direction of travel: one of the two just computed unless the
    // guess is corrected (rare: x within rounding of a boundary).
    plane[a] = select(pos[a], b_hi, b_lo);
    if constexpr (K == 1) {
      // One ray: the correction right away (measured faster than one test after all three axes).
      if (below | above) [[unlikely]] {
        w.c[a] = below ? w.c[a] - 1 : w.c[a] + 1;
        plane[a] = grid_plane<K>(gb, a, pos[a] ? w.c[a] + 1 : w.c[a]);
      }
    } else {
      off = off | below | above;
    }
  }
  if (any(off)) [[unlikely]] {
    // The tests again (fewer masks live through the common path), then the step.
    for (int a = 0; a < 3; ++a) {
      F b_lo, b_hi;
      grid_cell_planes<K>(gb, a, w.c[a], b_lo, b_hi);
      vbool<K> below, above;
      off_by_one(a, w.c[a], b_lo, b_hi, below, above);
      w.c[a] = select(below, w.c[a] - I(1), select(above, w.c[a] + I(1), w.c[a]));
      plane[a] = grid_plane<K>(gb, a, select(pos[a], w.c[a] + I(1), w.c[a]));
    }
  }
  for (int a = 0; a < 3; ++a) {
    w.step[a] = select(pos[a], I(1), select(neg[a], I(-1), I(0)));
    w.t_next[a] = select(pos[a] | neg[a], (plane[a] - r.org[a]) * w.pre.rdir[a], F(kInf));
  }
}

/// The exit t of the first piece: the nearest crossing, never before the entry (where the robust
/// clip accepted a segment that only touches the grid within its error margin, boundary crossings
/// can fall before the entry point) and never after the clipped segment's end.
template <int K>
ISECT_INLINE vfloat<K> grid_piece_exit(const vfloat<K> (&t_next)[3], vfloat<K> t_end, vfloat<K> t_enter) {
  return max(min(t_next[0], min(t_next[1], min(t_next[2], t_end))), t_enter);
}

/// The cell number x + nx·(y + ny·z) as the walk reports it: x + y·nx + z·(nx·ny).
template <int K>
ISECT_INLINE vint<K> grid_cell_number(const GridBoundaries& gb, const vint<K> (&c)[3]) {
  return c[0] + c[1] * vint<K>(gb.n[0]) + c[2] * vint<K>(gb.n[0] * gb.n[1]);
}

/// Walks the grid for K rays; calls emit(const GridStep<K>&) once per step while any lane is
/// active. emit returns false to stop early (closest hit: after the first step).
template <int K, class Emit>
ISECT_INLINE void grid_walk(const RayK<K>& r, const Grid& g, const GridBoundaries& gb, Emit&& emit) {
  using F = vfloat<K>;
  using I = vint<K>;
  GridStart<K> w;
  grid_clip<K>(r, g, w);
  vbool<K> active = w.clip.hit;
  if (none(active)) return;
  const BoxRay<BoxRobust, K>& pre = w.pre;
  const BoxTestResult<K>& clip = w.clip;
  const BoxFinal<K> face = box_finalize<BoxRobust, K>(pre, broadcast_box<K>(Box{g.lo, g.hi}), clip, kFieldNormal);
  grid_enter<K>(r, g, gb, w);

  const F zero(0.0f);
  I (&c)[3] = w.c;
  const I (&step)[3] = w.step;
  F (&t_next)[3] = w.t_next;
  const F t_end = clip.t_exit;
  GridStep<K> s;
  s.t_enter = clip.t;
  s.entry_axis = select(face.ng[0] != zero, I(0), select(face.ng[1] != zero, I(1), select(face.ng[2] != zero, I(2), I(-1))));
  for (int a = 0; a < 3; ++a) s.ng[a] = face.ng[a];
  while (any(active)) {
    s.active = active;
    s.cell = grid_cell_number<K>(gb, c);
    s.t_exit = grid_piece_exit<K>(t_next, t_end, s.t_enter);
    if (!emit(static_cast<const GridStep<K>&>(s))) return;
    // Step every axis whose boundary is crossed at t_exit (ties step together).
    // At the end of the segment a step out of the grid is not taken: the end point belongs to the
    // outermost column, so the other tied axes still move it into a (single-point) piece.
    const vbool<K> at_end = s.t_exit == t_end;
    vbool<K> stepped[3];
    vbool<K> any_step = splat_mask<K>(false);
    vbool<K> inside = active;
    for (int a = 0; a < 3; ++a) {
      stepped[a] = active & (t_next[a] == s.t_exit) & (t_next[a] <= t_end);
      const I moved = c[a] + step[a];
      const vbool<K> leaves = (moved < I(0)) | (I(gb.n[a]) < moved + I(1));
      stepped[a] = stepped[a] & !(leaves & at_end);
      any_step = any_step | stepped[a];
      c[a] = select(stepped[a], moved, c[a]);
      inside = inside & (I(-1) < c[a]) & (c[a] < I(gb.n[a]));
    }
    for (int a = 0; a < 3; ++a) {
      const vbool<K> pos = step[a] == I(1);
      const F plane = grid_plane<K>(gb, a, select(pos, c[a] + I(1), c[a]));
      t_next[a] = select(stepped[a], (plane - r.org[a]) * pre.rdir[a], t_next[a]);
    }
    active = active & any_step & inside;
    s.t_enter = s.t_exit;
    s.entry_axis = select(stepped[0], I(0), select(stepped[1], I(1), select(stepped[2], I(2), s.entry_axis)));
    for (int a = 0; a < 3; ++a) {
      const vbool<K> first = (a == 0) ? stepped[0] : (a == 1) ? (stepped[1] & !stepped[0]) : (stepped[2] & !stepped[0] & !stepped[1]);
      const F n = to_float(I(0) - step[a]);
      s.ng[a] = select(any_step, select(first, n, zero), s.ng[a]);
    }
  }
}

}  // namespace isect
