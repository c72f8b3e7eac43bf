//! How deep each skirt vertex hangs under an LOD patch's border ([`super`] explains skirts):
//! the gap the neighbour across can leave there.

use rustc_hash::FxHashSet;

use super::{cell, LodTree, Pick, LEFT, RIGHT, TOP};
use crate::model::terrain::Terrain;

impl LodTree {
    /// The level of the coarser patch drawn across a pick's `side`, if one is: the side lies
    /// on the border of the pick's ancestors up to some level, and the node across it at one
    /// of those levels is drawn.
    pub(super) fn coarser_across(&self, drawn: &FxHashSet<(usize, u32, u32)>, p: &Pick, side: usize) -> Option<usize> {
        let s = self.span(p.level, p.ix, p.iz);
        let (mut l, mut ix, mut iz) = (p.level, p.ix, p.iz);
        while l + 1 < self.levels.len() {
            let (pl, pix, piz) = (l + 1, ix / 2, iz / 2);
            let ps = self.span(pl, pix, piz);
            if ![s.x0 == ps.x0, s.x1 == ps.x1, s.z0 == ps.z0, s.z1 == ps.z1][side] {
                return None;
            }
            let across = match side {
                LEFT => pix.checked_sub(1).map(|x| (x, piz)),
                RIGHT => Some((pix + 1, piz)),
                TOP => piz.checked_sub(1).map(|z| (pix, z)),
                _ => Some((pix, piz + 1)),
            };
            if across.is_some_and(|(x, z)| drawn.contains(&(pl, x, z))) {
                return Some(pl);
            }
            (l, ix, iz) = (pl, pix, piz);
        }
        None
    }

    /// The skirt depth under the vertex at `t` along a pick's `side`, object units: the gap
    /// the neighbour can leave under the strip's two segments at this vertex, plus the margin.
    /// A skirt's bottom is linear between its vertices, so each of these bounds the gap:
    /// - a coarser neighbour at level M has, on this side, the lattice of this patch's level-M
    ///   ancestor, a subset of this patch's: both edges are linear between this patch's
    ///   vertices, and so is the gap, whose largest value is at a vertex: |field − M's
    ///   interpolation| here. `coarser` names M when it is known to be drawn (exact); else
    ///   every ancestor that still has this side on its border counts;
    /// - a finer neighbour's edge lies on the field at its own vertices, which may be any
    ///   texel between this patch's: the gap is at most |field − this patch's edge| over the
    ///   texels of the segments either side (finer patches hang their own skirts where they
    ///   are the higher).
    ///
    /// On the field's border both patches hold the vertex: no margin there, so the skirt
    /// hangs below the terrain's edge only by the gap it covers.
    pub(super) fn skirt_depth(&self, terrain: &Terrain, p: &Pick, side: usize, t: u32, coarser: Option<usize>) -> f32 {
        let (w, h) = (self.width, self.height);
        let s = self.span(p.level, p.ix, p.iz);
        let vertical = side == LEFT || side == RIGHT;
        let fixed = [s.x0, s.x1, s.z0, s.z1][side];
        let (a0, a1, end) = if vertical { (s.z0, s.z1, h - 1) } else { (s.x0, s.x1, w - 1) };
        let at = |a: u32| if vertical { terrain.field.at(fixed as i64, a as i64) } else { terrain.field.at(a as i64, fixed as i64) };
        let edge = |a: u32, shift: u32, lo: u32, hi: u32| {
            let (c, r, f) = cell(a, lo, hi, shift);
            at(c) + f * (at(r) - at(c))
        };
        let here = at(t);
        let mut gap = 0.0f32;
        if coarser.is_none() {
            let step = 1u32 << p.level;
            let (from, to) = (t.saturating_sub(step).max(a0), (t + step).min(a1));
            gap = (from..=to).map(|a| (at(a) - edge(a, p.level as u32, a0, a1)).abs()).fold(0.0f32, f32::max);
        }
        let (mut l, mut ix, mut iz) = (p.level, p.ix, p.iz);
        while l + 1 < self.levels.len() {
            let (pl, pix, piz) = (l + 1, ix / 2, iz / 2);
            let ps = self.span(pl, pix, piz);
            if ![s.x0 == ps.x0, s.x1 == ps.x1, s.z0 == ps.z0, s.z1 == ps.z1][side] {
                break;
            }
            if coarser.is_none_or(|m| m == pl) {
                let (b0, b1) = if vertical { (ps.z0, ps.z1) } else { (ps.x0, ps.x1) };
                gap = gap.max((here - edge(t, pl as u32, b0, b1)).abs());
            }
            (l, ix, iz) = (pl, pix, piz);
        }
        let margin = if t == 0 || t == end { 0.0 } else { p.margin };
        gap * terrain.height_scale.abs() + margin
    }
}
