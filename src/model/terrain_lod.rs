//! Level of detail for terrains (issue 13 §2): a chunked quadtree of grid patches, refined for
//! the camera until every visible patch's geometric error projects to at most `pixel_error`
//! pixels, with skirts against cracks and frustum culling.
//!
//! **Patches.** Every node is a patch of [`PATCH`] × [`PATCH`] quads (33 × 33 vertices). Level
//! 0, the leaves, samples every texel: the full-resolution grid. Each coarser level doubles the
//! texel spacing, so a node at level L covers `PATCH · 2^L` texels a side and its lattice
//! vertices sit at texels `x0 + k · 2^L`. The root is the first level whose one node covers the
//! whole field. A field whose sides are not `PATCH · 2^L + 1` (non-power-of-two, non-square) is
//! covered by clipping: a node's range stops at the last texel (W − 1, H − 1), and its last
//! lattice row or column is exactly that edge texel (a narrower last cell), so every patch
//! ends where the field ends, and no texel outside it is read. 32 quads: 2 048 triangles a
//! draw, large enough that the tree stays small (21 845 nodes for 4096²) and traversal is
//! free, small enough that refinement follows the view closely.
//!
//! **Vertices.** Lattice vertices are texels, so heights are the field's exactly (no
//! resampling) and positions are [`Terrain::grid_point`]'s mapping: X = −size.x/2 + x ·
//! size.x/(W − 1), Z likewise, y = h · `height_scale`. Normals are the field's at that texel
//! (so shading does not change with the level), UVs u = x/(W − 1), v = 1 − z/(H − 1), as
//! [`Terrain::grid`]. Triangles wind as the grid does (counter-clockwise from +y, the diagonal
//! from (x, z) to (x + 1, z + 1)).
//!
//! **Geometric error.** A node's error is the largest |field − patch surface| over every
//! full-resolution texel it covers, where the patch surface is its own triangles (the
//! piecewise-linear surface the GPU draws, the grid's diagonal), not a bilinear patch: this is
//! the error that is on screen. It is made monotone (a node's error is at least each
//! child's), so a refined node never has coarser-looking children and refinement is
//! consistent. All errors are measured once, in [`LodTree::new`], in normalised height units
//! (× |`height_scale`| when used), over every level: one pass over the field per level, split
//! over the CPU's threads in bands of rows.
//!
//! **Projection.** `error_px = error_world · viewport_h / (2 · tan(fov_y/2) · d)`, d the
//! distance from the eye to the nearest point of the node's world-space box (at least a small
//! epsilon, so an eye inside a box refines it). The box is the node's object-space box (its
//! XZ range, its texels' min and max height, less its skirt depth) through `model`, and its
//! world error is the object error times the length of `model`'s +Y axis. A node is refined
//! while `error_px > pixel_error` and it has children; nodes whose box is wholly outside one
//! plane of the view frustum (the 8 corners in clip space) are culled, with their subtrees.
//!
//! **Cracks: skirts.** Where patches of different levels meet, the finer one has vertices on
//! the shared edge that the coarser one interpolates over: a vertical gap. Skirts are vertical
//! strips hanging down (−y, object space) from each patch's border. They are chosen over
//! stitched edge strips because they need no knowledge of the neighbour's level and work for
//! any level difference (the quadtree is not restricted to one level between neighbours, and
//! stitching for arbitrary differences needs per-configuration index patterns), every patch
//! stays an independent 33 × 33 grid, and the cost is small (at most 4 · 32 · 2 triangles per
//! patch, 12.5 %, fill hidden under the surface).
//!
//! **Skirt depth.** Along a shared edge the gap is piecewise linear with breakpoints at the
//! finer patch's vertices, which lie on the field; there the gap is |coarser surface − field|
//! on the edge. And the coarser neighbour at level M has, on that edge, exactly the lattice of
//! this patch's own ancestor at level M (same-level nodes adjacent across a side share it).
//! So each skirt vertex hangs by the gap there (`LodTree::skirt_depth`): against the drawn
//! coarser neighbour, found among the ancestors that still have the side on their border,
//! exactly |field − its interpolation|; against finer neighbours (which hang their own skirts
//! where they are the higher), this patch's edge error over the vertex's two segments. Plus a
//! margin of one pixel at the patch's distance (and a floor of 1e-5 · |height_scale| for
//! rounding), which covers the raster slivers of T-junctions where the gap is zero, except on
//! the field's border, where both patches hold the vertex: there a skirt hangs by nothing, so
//! it does not show below the terrain's edge. Each node also stores per side the largest edge
//! error of it and its ancestors on that side, a bound for any neighbour (the culling box).
//! Sides on the field's border have no neighbour and get no skirt; sides whose same-level
//! neighbour is drawn share its vertices exactly and get none either.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::{Mat4, Vec3, Vec4};
use rustc_hash::FxHashSet;

use super::terrain::{mesh_of, HeightField, Terrain};
use crate::model::{Camera, Mesh};

/// Quads a patch side.
pub const PATCH: u32 = 32;

/// Sides of a patch, in [`Node::depth`] order.
const LEFT: usize = 0;
const RIGHT: usize = 1;
const TOP: usize = 2;
const BOTTOM: usize = 3;

/// The view LOD refines for: world-space camera and the target's size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodCamera {
    /// The eye, world space.
    pub eye: Vec3,
    /// World to clip (Vulkan: depth 0..1, y down), as the renderer draws with.
    pub view_proj: Mat4,
    /// The target's width and height, pixels.
    pub viewport: [u32; 2],
    /// Vertical field of view, degrees.
    pub fov_y: f32,
}

impl LodCamera {
    /// The view of `camera` on a `viewport`-sized target.
    pub fn new(camera: &Camera, viewport: [u32; 2]) -> Self {
        let aspect = viewport[0].max(1) as f32 / viewport[1].max(1) as f32;
        Self { eye: camera.eye, view_proj: camera.view_proj(aspect), viewport, fov_y: camera.fov_y }
    }

    /// Pixels per world unit at distance 1 along the view: viewport_h / (2 tan(fov_y / 2)).
    fn pixels_per_unit(&self) -> f32 {
        self.viewport[1].max(1) as f32 / (2.0 * (self.fov_y.to_radians() * 0.5).tan()).max(1e-12)
    }
}

/// What a selection drew.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LodStats {
    /// Patches drawn.
    pub patches: usize,
    /// Nodes culled by the frustum (each with its subtree).
    pub culled: usize,
    /// Triangles drawn, skirts included.
    pub triangles: usize,
    /// Of which skirts.
    pub skirt_triangles: usize,
    /// The full-resolution grid's triangles: (W − 1)(H − 1) · 2.
    pub full_triangles: u64,
    /// The largest projected error over the drawn patches, pixels.
    pub max_error_px: f32,
}

/// One node's measurements, normalised height units.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    /// Largest |field − patch| over the texels covered, at least each child's.
    error: f32,
    /// Smallest and largest height over the texels covered.
    lo: f32,
    hi: f32,
    /// Per side (left, right, top, bottom): the largest edge error of this node and of its
    /// ancestors that still have this side on their border: a bound on its skirt's depth.
    depth: [f32; 4],
}

/// One level of the tree: `nx × nz` nodes, row by row.
#[derive(Clone, Debug)]
struct Level {
    nx: u32,
    nz: u32,
    nodes: Vec<Node>,
}

/// Per-patch geometric errors at every level, made once per terrain.
#[derive(Clone, Debug)]
pub struct LodTree {
    width: u32,
    height: u32,
    /// Index 0 is the leaves (full resolution), the last the root.
    levels: Vec<Level>,
}

/// A node's texel range, inclusive at both ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Span {
    x0: u32,
    x1: u32,
    z0: u32,
    z1: u32,
}

/// A node picked for drawing.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pick {
    level: usize,
    ix: u32,
    iz: u32,
    /// Its projected error, pixels.
    error_px: f32,
    /// Skirt margin, object units: one pixel at its distance.
    margin: f32,
}

/// What the traversal chose.
#[derive(Clone, Debug, Default)]
struct Selection {
    picks: Vec<Pick>,
    culled: usize,
    max_error_px: f32,
}

/// A partial measurement of a node over a band of its rows; bands merge by max / min.
#[derive(Clone, Copy, Debug)]
struct Raw {
    error: f32,
    lo: f32,
    hi: f32,
    edge: [f32; 4],
}

impl Raw {
    const EMPTY: Raw = Raw { error: 0.0, lo: f32::INFINITY, hi: f32::NEG_INFINITY, edge: [0.0; 4] };

    fn merge(&mut self, o: &Raw) {
        self.error = self.error.max(o.error);
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
        for (a, b) in self.edge.iter_mut().zip(o.edge) {
            *a = a.max(b);
        }
    }
}

/// The lattice of one axis of a node: `a0, a0 + s, …` below `a1`, then `a1` itself.
fn lattice(a0: u32, a1: u32, s: u32) -> impl Iterator<Item = u32> {
    (a0..a1).step_by(s as usize).chain(std::iter::once(a1))
}

/// The lattice cell of texel `t` on an axis from `a0` to `a1` at spacing `1 << shift`: its
/// lower and upper lattice coordinates and the fraction between them.
#[inline]
fn cell(t: u32, a0: u32, a1: u32, shift: u32) -> (u32, u32, f32) {
    let c = (a0 + (((t - a0) >> shift) << shift)).min(a1);
    let r = (c + (1 << shift)).min(a1);
    let f = if r > c { (t - c) as f32 / (r - c) as f32 } else { 0.0 };
    (c, r, f)
}

/// The height of the patch's triangles in a cell with corners a (c, c), b (r, c), c (r, r),
/// d (c, r) at fractions (fx, fz): the diagonal a–c, as [`Terrain::grid`] splits its quads.
#[inline]
fn triangle_height(a: f32, b: f32, c: f32, d: f32, fx: f32, fz: f32) -> f32 {
    if fz >= fx {
        a + fz * (d - a) + fx * (c - d)
    } else {
        a + fx * (b - a) + fz * (c - b)
    }
}

/// Measures a node at level `shift` over its rows `z_from..=z_to`.
fn measure(field: &HeightField, span: Span, shift: u32, z_from: u32, z_to: u32) -> Raw {
    let w = field.width as usize;
    let v = &field.values[..];
    let mut out = Raw::EMPTY;
    for z in z_from..=z_to {
        let row = &v[z as usize * w..(z as usize + 1) * w];
        let (mut lo, mut hi) = (out.lo, out.hi);
        for &h in &row[span.x0 as usize..=span.x1 as usize] {
            lo = lo.min(h);
            hi = hi.max(h);
        }
        out.lo = lo;
        out.hi = hi;
        if shift == 0 {
            continue; // Leaves sample every texel: no error.
        }
        let (cz, rz, fz) = cell(z, span.z0, span.z1, shift);
        let (rc, rr) = (&v[cz as usize * w..], &v[rz as usize * w..]);
        let mut row_err = 0.0f32;
        for x in span.x0..=span.x1 {
            let (cx, rx, fx) = cell(x, span.x0, span.x1, shift);
            let (cx, rx) = (cx as usize, rx as usize);
            let h = triangle_height(rc[cx], rc[rx], rr[rx], rr[cx], fx, fz);
            row_err = row_err.max((row[x as usize] - h).abs());
        }
        out.error = out.error.max(row_err);
        // Left and right sides are lattice columns (fx = 0): linear along z.
        for (side, x) in [(LEFT, span.x0 as usize), (RIGHT, span.x1 as usize)] {
            let h = rc[x] + fz * (rr[x] - rc[x]);
            out.edge[side] = out.edge[side].max((row[x] - h).abs());
        }
        if z == span.z0 {
            out.edge[TOP] = row_err;
        }
        if z == span.z1 {
            out.edge[BOTTOM] = out.edge[BOTTOM].max(row_err);
        }
    }
    out
}

/// Rows of texels per work item when a level is measured in parallel.
const BAND: u32 = 64;

impl LodTree {
    /// Measures every node of every level of `terrain`'s field.
    pub fn new(terrain: &Terrain) -> Self {
        let field = &terrain.field;
        let (width, height) = (field.width, field.height);
        if width < 2 || height < 2 {
            return Self { width, height, levels: Vec::new() };
        }
        let side = (width - 1).max(height - 1);
        let mut root = 0u32;
        while (PATCH << root) < side {
            root += 1;
        }
        let mut levels: Vec<Level> = (0..=root).map(|l| Self::measure_level(field, l)).collect();
        // Monotone errors, bottom up.
        for l in 1..levels.len() {
            let (below, above) = levels.split_at_mut(l);
            let (child, parent) = (&below[l - 1], &mut above[0]);
            for iz in 0..child.nz {
                for ix in 0..child.nx {
                    let e = child.nodes[(iz * child.nx + ix) as usize].error;
                    let p = &mut parent.nodes[((iz / 2) * parent.nx + ix / 2) as usize];
                    p.error = p.error.max(e);
                }
            }
        }
        let mut tree = Self { width, height, levels };
        // Skirt depths, top down: a side inherits its parent's while it lies on the parent's
        // same side.
        for l in (0..tree.levels.len().saturating_sub(1)).rev() {
            let pl = l + 1;
            for iz in 0..tree.levels[l].nz {
                for ix in 0..tree.levels[l].nx {
                    let (s, ps) = (tree.span(l, ix, iz), tree.span(pl, ix / 2, iz / 2));
                    let up = tree.levels[pl].nodes[((iz / 2) * tree.levels[pl].nx + ix / 2) as usize].depth;
                    let on = [s.x0 == ps.x0, s.x1 == ps.x1, s.z0 == ps.z0, s.z1 == ps.z1];
                    let nx = tree.levels[l].nx;
                    let d = &mut tree.levels[l].nodes[(iz * nx + ix) as usize].depth;
                    for side in 0..4 {
                        if on[side] {
                            d[side] = d[side].max(up[side]);
                        }
                    }
                }
            }
        }
        tree
    }

    /// Nodes a side at level `l`.
    fn count(width: u32, height: u32, l: u32) -> (u32, u32) {
        let n = PATCH << l;
        ((width - 1).div_ceil(n), (height - 1).div_ceil(n))
    }

    /// The texel range of node (ix, iz) at level `l`.
    fn span(&self, l: usize, ix: u32, iz: u32) -> Span {
        let n = PATCH << l;
        Span { x0: ix * n, x1: ((ix + 1) * n).min(self.width - 1), z0: iz * n, z1: ((iz + 1) * n).min(self.height - 1) }
    }

    /// Measures one level: work items are bands of [`BAND`] rows of one node, taken by the
    /// CPU's threads in turn, then merged per node.
    fn measure_level(field: &HeightField, l: u32) -> Level {
        let (nx, nz) = Self::count(field.width, field.height, l);
        let n = PATCH << l;
        let span = |ix: u32, iz: u32| Span { x0: ix * n, x1: ((ix + 1) * n).min(field.width - 1), z0: iz * n, z1: ((iz + 1) * n).min(field.height - 1) };
        let mut items = Vec::new();
        for iz in 0..nz {
            for ix in 0..nx {
                let s = span(ix, iz);
                let mut z = s.z0;
                while z <= s.z1 {
                    let to = (z + BAND - 1).min(s.z1);
                    items.push((iz * nx + ix, s, z, to));
                    z = to + 1;
                }
            }
        }
        let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).min(items.len());
        let texels = field.width as u64 * field.height as u64;
        let parts: Vec<(u32, Raw)> = if threads <= 1 || texels < 1 << 16 {
            items.iter().map(|&(k, s, a, b)| (k, measure(field, s, l, a, b))).collect()
        } else {
            let next = AtomicUsize::new(0);
            std::thread::scope(|scope| {
                let workers: Vec<_> = (0..threads)
                    .map(|_| {
                        scope.spawn(|| {
                            let mut out = Vec::new();
                            loop {
                                let i = next.fetch_add(1, Ordering::Relaxed);
                                let Some(&(k, s, a, b)) = items.get(i) else { break };
                                out.push((k, measure(field, s, l, a, b)));
                            }
                            out
                        })
                    })
                    .collect();
                workers.into_iter().flat_map(|w| w.join().expect("a terrain LOD worker panicked")).collect()
            })
        };
        let mut raw = vec![Raw::EMPTY; (nx * nz) as usize];
        for (k, r) in &parts {
            raw[*k as usize].merge(r);
        }
        let nodes = raw.into_iter().map(|r| Node { error: r.error, lo: r.lo, hi: r.hi, depth: r.edge }).collect();
        Level { nx, nz, nodes }
    }

    fn node(&self, l: usize, ix: u32, iz: u32) -> &Node {
        let level = &self.levels[l];
        &level.nodes[(iz * level.nx + ix) as usize]
    }

    /// Object-space X of texel column x and Z of texel row z: [`Terrain::grid_point`]'s.
    fn xz(&self, terrain: &Terrain, x: u32, z: u32) -> (f32, f32) {
        let fx = x as f64 / (self.width - 1) as f64;
        let fz = z as f64 / (self.height - 1) as f64;
        let sx = terrain.size[0] as f64;
        let sz = terrain.size[1] as f64;
        ((-sx / 2.0 + fx * sx) as f32, (-sz / 2.0 + fz * sz) as f32)
    }

    /// The patches to draw: refined while over `pixel_error`, culled by the frustum.
    fn choose(&self, terrain: &Terrain, model: Mat4, camera: &LodCamera, pixel_error: f32) -> Selection {
        let mut sel = Selection::default();
        if self.levels.is_empty() {
            return sel;
        }
        // NaN refines nothing sensible: take the default; a negative error refines to leaves.
        let pixel_error = if pixel_error.is_nan() { 1.0 } else { pixel_error.max(0.0) };
        let hs = terrain.height_scale;
        let y_scale = model.transform_vector3(Vec3::Y).length();
        let mvp = camera.view_proj * model;
        let k = camera.pixels_per_unit();
        let root = self.levels.len() - 1;
        let mut stack = vec![(root, 0u32, 0u32)];
        while let Some((l, ix, iz)) = stack.pop() {
            let node = self.node(l, ix, iz);
            let s = self.span(l, ix, iz);
            let (xa, za) = self.xz(terrain, s.x0, s.z0);
            let (xb, zb) = self.xz(terrain, s.x1, s.z1);
            let (ya, yb) = (node.lo * hs, node.hi * hs);
            let skirt = node.depth.iter().fold(0.0f32, |a, &b| a.max(b)) * hs.abs();
            let (y0, y1) = (ya.min(yb) - skirt, ya.max(yb));
            let corners: [Vec3; 8] = std::array::from_fn(|i| {
                Vec3::new(if i & 1 == 0 { xa } else { xb }, if i & 2 == 0 { y0 } else { y1 }, if i & 4 == 0 { za } else { zb })
            });
            if outside(&mvp, &corners) {
                sel.culled += 1;
                continue;
            }
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for c in &corners {
                let w = model.transform_point3(*c);
                lo = lo.min(w);
                hi = hi.max(w);
            }
            let d = (camera.eye.clamp(lo, hi) - camera.eye).length().max(1e-6);
            let error_px = node.error * hs.abs() * y_scale * k / d;
            if error_px > pixel_error && l > 0 {
                let (cnx, cnz) = (self.levels[l - 1].nx, self.levels[l - 1].nz);
                for (cx, cz) in [(2 * ix, 2 * iz), (2 * ix + 1, 2 * iz), (2 * ix, 2 * iz + 1), (2 * ix + 1, 2 * iz + 1)] {
                    if cx < cnx && cz < cnz {
                        stack.push((l - 1, cx, cz));
                    }
                }
                continue;
            }
            // One pixel at this distance, in object units, and a floor for rounding.
            let margin = (d / k / y_scale.max(1e-30)).max(1e-5 * hs.abs());
            sel.max_error_px = sel.max_error_px.max(error_px);
            sel.picks.push(Pick { level: l, ix, iz, error_px, margin });
        }
        sel
    }

    /// The patches for `camera` with the terrain placed by `model` (its object transform), as
    /// one mesh (one material, `Material::white()` via `terrain::mesh_of`) plus skirts, and
    /// what was drawn. A NaN `pixel_error` is taken as the default 1.0, a negative one as 0
    /// (refine wherever there is any error).
    pub fn select(&self, terrain: &Terrain, model: Mat4, camera: &LodCamera, pixel_error: f32) -> (Mesh, LodStats) {
        assert_eq!((terrain.field.width, terrain.field.height), (self.width, self.height), "a LodTree is for the terrain it was made from");
        let sel = self.choose(terrain, model, camera, pixel_error);
        let drawn: FxHashSet<(usize, u32, u32)> = sel.picks.iter().map(|p| (p.level, p.ix, p.iz)).collect();
        let (w, h) = (self.width, self.height);
        let (mut positions, mut normals, mut uvs, mut indices) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut skirt_triangles = 0usize;
        let hs = terrain.height_scale;
        for p in &sel.picks {
            let s = self.span(p.level, p.ix, p.iz);
            let step = 1u32 << p.level;
            let cols: Vec<u32> = lattice(s.x0, s.x1, step).collect();
            let rows: Vec<u32> = lattice(s.z0, s.z1, step).collect();
            let (nc, nr) = (cols.len() as u32, rows.len() as u32);
            let base = positions.len() as u32;
            for &z in &rows {
                for &x in &cols {
                    let (px, pz) = self.xz(terrain, x, z);
                    let y = (terrain.field.at(x as i64, z as i64) as f64 * hs as f64) as f32;
                    positions.push([px, y, pz]);
                    normals.push(terrain.field.normal(x as i64, z as i64, terrain.size, hs, terrain.normals));
                    uvs.push([x as f32 / (w - 1) as f32, 1.0 - z as f32 / (h - 1) as f32]);
                }
            }
            for j in 0..nr - 1 {
                for i in 0..nc - 1 {
                    let a = base + j * nc + i;
                    let (b, c, d) = (a + 1, a + nc + 1, a + nc);
                    indices.extend_from_slice(&[a, d, c, a, c, b]);
                }
            }
            // Skirts: the side's vertices, in order, and whether the strip must be flipped to
            // face outwards (left −x, right +x, top −z, bottom +z).
            let sides: [(usize, bool, bool, Vec<u32>); 4] = [
                (LEFT, s.x0 == 0, p.ix > 0 && drawn.contains(&(p.level, p.ix - 1, p.iz)), (0..nr).map(|j| base + j * nc).collect()),
                (RIGHT, s.x1 == w - 1, drawn.contains(&(p.level, p.ix + 1, p.iz)), (0..nr).map(|j| base + j * nc + nc - 1).collect()),
                (TOP, s.z0 == 0, p.iz > 0 && drawn.contains(&(p.level, p.ix, p.iz - 1)), (0..nc).map(|i| base + i).collect()),
                (BOTTOM, s.z1 == h - 1, drawn.contains(&(p.level, p.ix, p.iz + 1)), (0..nc).map(|i| base + (nr - 1) * nc + i).collect()),
            ];
            for (side, border, shared, top) in sides {
                // `skirts = false` is a debugging aid: it shows the cracks skirts hide.
                if border || shared || !terrain.skirts {
                    continue;
                }
                let along = if side == LEFT || side == RIGHT { &rows } else { &cols };
                let coarser = self.coarser_across(&drawn, p, side);
                let first = positions.len() as u32;
                for (&t, &a) in top.iter().zip(along) {
                    let [x, y, z] = positions[t as usize];
                    positions.push([x, y - self.skirt_depth(terrain, p, side, a, coarser), z]);
                    normals.push(normals[t as usize]);
                    uvs.push(uvs[t as usize]);
                }
                let flip = side == RIGHT || side == TOP;
                for n in 0..top.len() - 1 {
                    let (t0, t1) = (top[n], top[n + 1]);
                    let (b0, b1) = (first + n as u32, first + n as u32 + 1);
                    if flip {
                        indices.extend_from_slice(&[t0, b1, b0, t0, t1, b1]);
                    } else {
                        indices.extend_from_slice(&[t0, b0, b1, t0, b1, t1]);
                    }
                    skirt_triangles += 2;
                }
            }
        }
        let stats = LodStats {
            patches: sel.picks.len(),
            culled: sel.culled,
            triangles: indices.len() / 3,
            skirt_triangles,
            full_triangles: (w as u64 - 1) * (h as u64 - 1) * 2,
            max_error_px: sel.max_error_px,
        };
        (mesh_of(positions, normals, uvs, indices), stats)
    }
}

/// Whether the box of these 8 object-space corners is wholly outside one plane of the clip
/// volume of `mvp` (Vulkan: −w ≤ x, y ≤ w, 0 ≤ z ≤ w). Conservative: a box crossing a corner of
/// the frustum outside it is kept.
fn outside(mvp: &Mat4, corners: &[Vec3; 8]) -> bool {
    let clip: [Vec4; 8] = std::array::from_fn(|i| *mvp * corners[i].extend(1.0));
    let all = |f: &dyn Fn(&Vec4) -> bool| clip.iter().all(f);
    all(&|c| c.x < -c.w) || all(&|c| c.x > c.w) || all(&|c| c.y < -c.w) || all(&|c| c.y > c.w) || all(&|c| c.z < 0.0) || all(&|c| c.z > c.w)
}

#[path = "terrain_skirts.rs"]
mod skirts;

#[cfg(test)]
#[path = "terrain_lod_tests.rs"]
mod tests;
