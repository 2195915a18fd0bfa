//! The rates of change: continuity, eq. (4) of the paper, and momentum, eq. (5), with the optional
//! terms of the `delta` scheme.
//!
//! For fluid particle i and neighbour j (fluid or ghost), with xᵢⱼ = xᵢ − xⱼ, uᵢⱼ = uᵢ − uⱼ,
//! ∇ᵢWᵢⱼ = (dW/dr / r) xᵢⱼ and Vⱼ = mⱼ/ρⱼ:
//! - dρᵢ/dt = Σ mⱼ uᵢⱼ·∇ᵢWᵢⱼ + δ h c0 Σ ψᵢⱼ·∇ᵢWᵢⱼ Vⱼ, with the density diffusion of Molteni &
//!   Colagrossi (2009) taken on the dynamic density (Fourtakas et al. 2019):
//!   ψᵢⱼ = 2 [(ρⱼ − ρ_H,ⱼ) − (ρᵢ − ρ_H,ᵢ)] (xⱼ − xᵢ)/rᵢⱼ², ρ_H the density of the hydrostatic
//!   pressure of the body force b at the point ([`Hydrostatic`](super::eos::Hydrostatic)), so that
//!   hydrostatics is not diffused. Through the equation of state, not its linearisation
//!   ρ0 b·(xⱼ − xᵢ)/c0² (Fourtakas'): the Tait curve's slope at the bottom differs from 1/c0² by 2.9 %
//!   at k = 200 and 13 % at k = 40, and diffusing that remainder was measured to sink the liquid
//!   at rest (k = 40, nx = 30: mean level −14.9 mm in 20 s, +1.7 mm through the equation of
//!   state; `delta_with_surface_diffusion_lets_the_level_rise_at_rest` in `tests/sph.rs`). With
//!   `delta.surface_diffusion = false` (the default)
//!   each pair's diffusion is weighted by the smaller of its points' [`surface_weight`]s (none
//!   where the kernel is truncated);
//! - duᵢ/dt = −Σ mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ²) ∇ᵢWᵢⱼ + Σ mⱼ (μᵢ+μⱼ)/(ρᵢρⱼ) (xᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + 0.01h²) uᵢⱼ
//!   − Σ mⱼ Πᵢⱼ ∇ᵢWᵢⱼ + b, with Πᵢⱼ = −α h c0 (uᵢⱼ·xᵢⱼ)/(ρ̄ᵢⱼ (rᵢⱼ² + 0.01h²)) for approaching pairs
//!   (Monaghan 1992; α = 0 in the seed scheme).
//!
//! The viscous term is the first-derivative Laplacian of Monaghan (1995, the paper's ref. 16; also
//! Morris et al. 1997): eq. (5) prints its factors in a loose order, and this is the form that
//! approximates μ∇²u. The body force per unit mass in the tank frame is b = (−a_x, −g).
//!
//! Every term is antisymmetric in the pair, so each pair is evaluated once (Newton's third law),
//! from whichever of its points comes first in the cell order, and its terms are added to both:
//! duᵢ/dt += mⱼ gᵢⱼ and duⱼ/dt −= mᵢ gᵢⱼ, with
//! gᵢⱼ = −(pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ + 2μ/(ρᵢρⱼ) (xᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + 0.01h²) uᵢⱼ
//! (ghosts receive nothing). The points are swept in
//! blocks of cell rows ([`BLOCK_ROWS`](super::cell_list::BLOCK_ROWS)), one task of the step's
//! [`Team`] each,
//! whose pairs reach only into the next block: a task sums into its own block and into a spill
//! for the next, added after all tasks. No two tasks write one sum, and every sum is taken in the
//! same order whatever the number of threads.
//!
//! Each point's pairs go through three stages: its neighbours are gathered (the candidates of its
//! forward stencil within the radius, without a branch on the distance), their terms computed
//! elementwise over arrays — vectorised, four lanes wide with AVX2 where the machine has it
//! (checked at run time, so the binary still runs on any x86-64), two with SSE2 — and then summed
//! in the pairs' order. Every element is computed with the same operations in the same order as a
//! scalar loop would, and IEEE arithmetic rounds each the same in any lane: the rates are bitwise
//! those of the one scalar loop over the candidates this replaces, on any machine.

use super::kernel::{Kernel, SmoothingKernel};
use super::neighbourhood::{Neighbourhood, Packed};
use super::particles::Particles;
use super::team::Team;
use std::ops::Range;
use std::sync::{Mutex, MutexGuard};

/// The optional terms of the `delta` scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dissipation {
    /// δ h c0 [m²/s] of the density diffusion (0: none).
    pub diffusion: f64,
    /// α h c0 [m²/s] of the artificial viscosity (0: none).
    pub artificial_viscosity: f64,
}

/// Which rates an evaluation computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terms {
    All,
    /// The accelerations only; the density slot holds the kernel sum Σ Vⱼ Wᵢⱼ (the particle's own
    /// term included: 1 in a full kernel) when [`RateInputs::kernel_sum`], else zero.
    Momentum,
}

/// Physical constants of one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct RateInputs {
    pub kernel: Kernel,
    /// Dynamic viscosity μ [Pa·s].
    pub viscosity: f64,
    /// Body force per unit mass (−a_x, −g) [m/s²].
    pub body: (f64, f64),
    pub dissipation: Dissipation,
    /// Whether a [`Terms::Momentum`] pass sums the kernel (for `delta.surface_diffusion = false`).
    pub kernel_sum: bool,
}

/// The buffers of the pair loops, one per block of cell rows, kept from pass to pass and from step
/// to step (allocated afresh, the kept pairs and the sums of every block and pass were page-faulted
/// in anew each time: 5 % of a two-thread run at nx = 120); and after a [`Terms::Momentum`] pass, its
/// interacting pairs and their kernel-gradient factors, so that a second pass at the same positions
/// (the continuity pass of the symplectic-Euler step) needs no neighbour search, square root or
/// kernel: per block, in loop order. What they hold never reaches a result unwritten.
#[derive(Debug, Default)]
pub struct PairList {
    blocks: Vec<Mutex<BlockWork>>,
}

/// A model's clone starts with empty buffers.
impl Clone for PairList {
    fn clone(&self) -> PairList {
        PairList::default()
    }
}

impl PairList {
    /// At least `blocks` blocks' buffers.
    fn ensure(&mut self, blocks: usize) {
        if self.blocks.len() < blocks {
            self.blocks.resize_with(blocks, Default::default);
        }
    }
}

/// One block's buffers: its sums (its points' and then the next block's, see [`by_blocks`]), the
/// pairs of one point, and the block's kept pairs.
#[derive(Debug, Default)]
struct BlockWork {
    sums: Vec<Rate>,
    near: Near,
    kept: PairBlock,
}

#[derive(Clone, Debug, Default)]
struct PairBlock {
    /// `ends[a]`: the end in `b`/`f` of the pairs of the block's a-th point.
    ends: Vec<u32>,
    /// Sorted position of the pair's second point, and ∇W/r of the pair.
    b: Vec<u32>,
    f: Vec<f64>,
}

/// Rates of one point, in the cell order of the neighbourhood: [dρ/dt, du/dt, dv/dt].
type Rate = [f64; 3];

/// Rates of all fluid particles, flattened as [ρ̇…, u̇…, v̇…], and the number of interactions
/// (terms one particle receives from one neighbour: two per fluid pair, one per fluid–ghost pair).
/// With [`Terms::Momentum`], the pairs are kept in `work` for [`continuity_over`].
pub fn rates(
    team: &Team,
    nb: &Neighbourhood,
    fluid: &Particles,
    c: &RateInputs,
    terms: Terms,
    work: &mut PairList,
) -> (Vec<f64>, u64) {
    work.ensure(nb.cells.block_bounds().len() - 1);
    let n = fluid.len();
    let mut out = vec![0.0; 3 * n];
    let emit = |k: usize, r: Rate| {
        if nb.fluid[k] {
            let i = nb.mirror[k].source as usize;
            (out[i], out[n + i], out[2 * n + i]) = (r[0], r[1] + c.body.0, r[2] + c.body.1);
        }
    };
    // One monomorphised loop per kernel and set of terms: no per-pair test of what to compute.
    let pairs = match (c.kernel, terms) {
        (Kernel::Spiky(k), Terms::All) => pair_loop::<_, false>(team, k, nb, c, work, emit),
        (Kernel::Wendland(k), Terms::All) => pair_loop::<_, false>(team, k, nb, c, work, emit),
        (Kernel::Spiky(k), Terms::Momentum) => pair_loop::<_, true>(team, k, nb, c, work, emit),
        (Kernel::Wendland(k), Terms::Momentum) => pair_loop::<_, true>(team, k, nb, c, work, emit),
    };
    (out, pairs)
}

/// The density rates [ρ̇…] over the pairs of `list` (kept at the same positions), with the
/// neighbourhood's current velocities: the same figures as the density rates of [`Terms::All`],
/// unless the neighbourhood carries diffusion weights (each pair's diffusion times the smaller of
/// its points').
pub fn continuity_over(
    team: &Team,
    list: &PairList,
    nb: &Neighbourhood,
    fluid: &Particles,
    c: &RateInputs,
) -> Vec<f64> {
    let weighted = !nb.diffusion_weight.is_empty();
    let mut drho = vec![0.0; fluid.len()];
    let emit = |k: usize, r: Rate| {
        if nb.fluid[k] {
            drho[nb.mirror[k].source as usize] = r[0];
        }
    };
    by_blocks(team, nb, list, emit, |_, points, sums, _, kept| {
        let first = points.start;
        let mut start = 0;
        for (a, &end) in (first..).zip(&kept.ends) {
            let qa = &nb.packed[a];
            let mut drho = 0.0;
            for (&b, &f) in kept.b[start..end as usize].iter().zip(&kept.f[start..end as usize]) {
                let b = b as usize;
                let weight = if weighted { nb.diffusion_weight[a].min(nb.diffusion_weight[b]) } else { 1.0 };
                let (ca, cb) = continuity(qa, &nb.packed[b], f, c, weight);
                drho += ca;
                // A ghost's sums are never read: written without a branch.
                sums[b - first][0] += cb;
            }
            sums[a - first][0] += drho;
            start = end as usize;
        }
    });
    drho
}

/// The density diffusion's weight at a particle of kernel sum Σ Vⱼ Wᵢⱼ (`delta.surface_diffusion
/// = false`): 1 from 0.95 (the bulk, 1 in a full kernel), fading linearly to 0 at 0.8 (the top
/// rows, ≈ 0.5 on the surface). Measured with the fade over 0.7–0.9 instead: the same figures within
/// a tenth of a point.
pub fn surface_weight(kernel_sum: f64) -> f64 {
    const NONE: f64 = 0.8;
    const FULL: f64 = 0.95;
    ((kernel_sum - NONE) / (FULL - NONE)).clamp(0.0, 1.0)
}

/// Pair (a, b)'s terms of dρₐ/dt and dρ_b/dt: f = ∇W/r, the diffusion times `weight`.
#[inline(always)]
fn continuity(qa: &Packed, qb: &Packed, f: f64, c: &RateInputs, weight: f64) -> (f64, f64) {
    let (dx, dy) = (qa.x - qb.x, qa.y - qb.y);
    let div = f * ((qa.u - qb.u) * dx + (qa.v - qb.v) * dy);
    let (mut ca, mut cb) = (qb.m * div, qa.m * div);
    let d = &c.dissipation;
    if d.diffusion > 0.0 {
        // ψₐ_b·∇ₐW = −2 D f with D = (ρ_b − ρ_H,b) − (ρₐ − ρ_H,ₐ), and ψ_bₐ·∇_bW = +2 D f.
        let dynamic = qb.rho_dynamic - qa.rho_dynamic;
        let diffused = 2.0 * d.diffusion * dynamic * f * weight;
        ca -= qb.volume() * diffused;
        cb += qa.volume() * diffused;
    }
    (ca, cb)
}

/// Runs `sweep(block, points, sums, near, kept)` for every block of the neighbourhood's cell list
/// (see [`CellList::block_bounds`](super::cell_list::CellList::block_bounds)), one task of the
/// `team` each, with the block's buffers of `work`: `points` are the block's sorted positions, and
/// `sums` (zeroed) holds the block's points and then the next block's (its spill), from
/// `points.start` on. Then, in cell order, calls `emit(k, rate)` with the rate of every point k:
/// its block's sum plus the spill of the block below. Returns what each sweep returned.
fn by_blocks<T: Send>(
    team: &Team,
    nb: &Neighbourhood,
    work: &PairList,
    mut emit: impl FnMut(usize, Rate),
    sweep: impl Fn(usize, Range<usize>, &mut [Rate], &mut Near, &mut PairBlock) -> T + Sync,
) -> Vec<T> {
    let bounds = nb.cells.block_bounds();
    let blocks = bounds.len() - 1;
    let results = team.map(blocks, |block| {
        let mut guard = lock(&work.blocks[block]);
        let BlockWork { sums, near, kept } = &mut *guard;
        // One buffer for both, so that a sum needs no test of which it falls in.
        sums.clear();
        sums.resize(bounds[(block + 2).min(blocks)] - bounds[block], [0.0; 3]);
        sweep(block, bounds[block]..bounds[block + 1], sums, near, kept)
    });
    for block in 0..blocks {
        let own = lock(&work.blocks[block]);
        let below = (block > 0).then(|| lock(&work.blocks[block - 1]));
        let points = bounds[block + 1] - bounds[block];
        let spill = below.as_ref().map_or(&[][..], |b| &b.sums[bounds[block] - bounds[block - 1]..]);
        for (offset, r) in own.sums[..points].iter().enumerate() {
            let s = spill.get(offset).unwrap_or(&[0.0; 3]);
            emit(bounds[block] + offset, [r[0] + s[0], r[1] + s[1], r[2] + s[2]]);
        }
    }
    results
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The most pairs per point a kept list reserves room for: 85 at delta's largest h = 3Δx (R = 6Δx),
/// half as many again for disorder included; NaN reserves this many too.
const MAX_RESERVED_PAIRS: f64 = 256.0;

/// Pairs per point the [`Near`] arrays are padded to a multiple of, so that the vectorised loop
/// over the terms has no scalar remainder (eight: two AVX2 vectors of four).
const LANES: usize = 8;

/// One point's neighbours within the kernel radius (the candidates of its forward stencil that
/// interact with it), gathered before any term is computed, their values, and then their terms:
/// struct of arrays, so that the loop over the terms reads and writes only contiguous arrays,
/// without a branch, and vectorises (see [`pair_terms`]).
#[derive(Debug, Default)]
struct Near {
    /// Sorted position of the neighbour.
    b: Vec<u32>,
    /// Offset xₐ − x_b [m] and its square; uₐ − u_b [m/s].
    dx: Vec<f64>,
    dy: Vec<f64>,
    r2: Vec<f64>,
    du: Vec<f64>,
    dv: Vec<f64>,
    /// The neighbour's p/ρ², 1/ρ, m, m/ρ and ρ − ρ_H (as [`Packed`] gives them).
    p_over_rho2: Vec<f64>,
    inv_rho: Vec<f64>,
    m: Vec<f64>,
    volume: Vec<f64>,
    rho_dynamic: Vec<f64>,
    /// ∇W/r; the pair's terms of dρₐ/dt and dρ_b/dt; m_b gₐ_b and mₐ gₐ_b (x and y).
    f: Vec<f64>,
    ca: Vec<f64>,
    cb: Vec<f64>,
    tx: Vec<f64>,
    ty: Vec<f64>,
    sx: Vec<f64>,
    sy: Vec<f64>,
}

impl Near {
    fn arrays(&mut self) -> [&mut Vec<f64>; 17] {
        [
            &mut self.dx,
            &mut self.dy,
            &mut self.r2,
            &mut self.du,
            &mut self.dv,
            &mut self.p_over_rho2,
            &mut self.inv_rho,
            &mut self.m,
            &mut self.volume,
            &mut self.rho_dynamic,
            &mut self.f,
            &mut self.ca,
            &mut self.cb,
            &mut self.tx,
            &mut self.ty,
            &mut self.sx,
            &mut self.sy,
        ]
    }

    /// Gathers the neighbours of point `a` (at `qa`, a fluid particle if `fa`) that interact with
    /// it, among the `candidates` ranges of sorted positions: within `r2max` of it, not on it, and
    /// not both ghosts; then their values, padded with harmless ones (a neighbour at half the
    /// radius) to a multiple of [`LANES`]. Returns how many, and the interactions they give (two
    /// per fluid pair). Without a branch on the candidate: every candidate is written and the
    /// count advances only for the kept ones.
    #[inline(always)]
    fn gather(
        &mut self,
        nb: &Neighbourhood,
        qa: &Packed,
        fa: bool,
        candidates: &[Range<usize>],
        r2max: f64,
    ) -> (usize, u64) {
        let total = candidates.iter().map(|r| r.len()).sum::<usize>() + LANES;
        if self.b.len() < total {
            self.arrays().into_iter().for_each(|v| v.resize(total, 0.0));
            self.b.resize(total, 0);
        }
        let (bs, dxs, dys, r2s) =
            (&mut self.b[..total], &mut self.dx[..total], &mut self.dy[..total], &mut self.r2[..total]);
        let (mut n, mut fluid_b) = (0, 0u64);
        for range in candidates {
            let start = range.start;
            for (offset, (qb, &fb)) in nb.packed[range.clone()].iter().zip(&nb.fluid[range.clone()]).enumerate() {
                let (dx, dy) = (qa.x - qb.x, qa.y - qb.y);
                let r2 = dx * dx + dy * dy;
                // r2 == 0: a ghost exactly on its particle, no direction. Ghosts do not interact
                // with each other. (A NaN distance is kept, as the step's checks report it.)
                let keep = ((r2 < r2max) | r2.is_nan()) & (r2 != 0.0) & (fa | fb);
                bs[n] = (start + offset) as u32;
                dxs[n] = dx;
                dys[n] = dy;
                r2s[n] = r2;
                n += keep as usize;
                fluid_b += (keep & fb) as u64;
            }
        }
        let padded = n.next_multiple_of(LANES);
        let (dus, dvs, pbs) = (&mut self.du[..padded], &mut self.dv[..padded], &mut self.p_over_rho2[..padded]);
        let (ibs, mbs, vbs) = (&mut self.inv_rho[..padded], &mut self.m[..padded], &mut self.volume[..padded]);
        let dynamic = &mut self.rho_dynamic[..padded];
        for k in 0..n {
            let qb = &nb.packed[bs[k] as usize];
            (dus[k], dvs[k], pbs[k]) = (qa.u - qb.u, qa.v - qb.v, qb.p_over_rho2);
            (ibs[k], mbs[k], vbs[k], dynamic[k]) = (qb.inv_rho, qb.m, qb.volume(), qb.rho_dynamic);
        }
        for k in n..padded {
            (dxs[k], dys[k], r2s[k], dus[k], dvs[k]) = (0.5 * r2max.sqrt(), 0.0, 0.25 * r2max, 0.0, 0.0);
            (pbs[k], ibs[k], mbs[k], vbs[k], dynamic[k]) = (0.0, qa.inv_rho, qa.m, qa.volume(), 0.0);
        }
        (n, fluid_b + if fa { n as u64 } else { 0 })
    }
}

/// The terms of the first `n` pairs of `near` (padded to a multiple of [`LANES`]) with point `qa`:
/// see [`pair_loop`]. Only elementwise arithmetic over contiguous arrays, each element's in the
/// order the equations give it: the same bits in any vector width. EXTRA: the kernel sum
/// (MOMENTUM_ONLY) or the density diffusion (else); ARTIFICIAL: the artificial viscosity. Constants,
/// so that the loop has no branch and vectorises.
#[inline(always)]
fn pair_terms<K: SmoothingKernel, const MOMENTUM_ONLY: bool, const EXTRA: bool, const ARTIFICIAL: bool>(
    kernel: K,
    c: &RateInputs,
    qa: &Packed,
    near: &mut Near,
    n: usize,
) {
    let n = n.next_multiple_of(LANES);
    let eta2 = 0.01 * kernel.h() * kernel.h();
    let d = c.dissipation;
    let visc_a = 2.0 * c.viscosity * qa.inv_rho;
    let (rho_a, volume_a) = (qa.rho(), qa.volume());
    let (dxs, dys, r2s, dus, dvs) = (&near.dx[..n], &near.dy[..n], &near.r2[..n], &near.du[..n], &near.dv[..n]);
    let (pbs, ibs, mbs, vbs) = (&near.p_over_rho2[..n], &near.inv_rho[..n], &near.m[..n], &near.volume[..n]);
    let dynamic_b = &near.rho_dynamic[..n];
    let (fs, cas, cbs) = (&mut near.f[..n], &mut near.ca[..n], &mut near.cb[..n]);
    let (txs, tys, sxs, sys) = (&mut near.tx[..n], &mut near.ty[..n], &mut near.sx[..n], &mut near.sy[..n]);
    // In chunks of LANES, each a fixed-length loop that unrolls into vector instructions (a loop
    // over all n left the usual pair counts, 20–40, to its scalar remainder).
    for k0 in (0..n).step_by(LANES) {
        let lanes = k0..k0 + LANES;
        let chunk = |s: &[f64]| -> [f64; LANES] { s[lanes.clone()].try_into().expect("a chunk of LANES") };
        let (dx, dy, r2, du, dv) = (chunk(dxs), chunk(dys), chunk(r2s), chunk(dus), chunk(dvs));
        let (pb, ib, mb, vb, dynamic) = (chunk(pbs), chunk(ibs), chunk(mbs), chunk(vbs), chunk(dynamic_b));
        let (mut f, mut ca, mut cb, mut tx, mut ty, mut sx, mut sy) =
            ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for l in 0..LANES {
            let (dx, dy, r2, du, dv) = (dx[l], dy[l], r2[l], du[l], dv[l]);
            let r = r2.sqrt();
            let fl = kernel.grad_factor(r);
            let mut pres = -(qa.p_over_rho2 + pb[l]) * fl;
            let ux = du * dx + dv * dy;
            if ARTIFICIAL {
                // Approaching pairs only, without a branch on the pair; ρ_b as [`Packed::rho`] gives it.
                let approach = if ux < 0.0 { ux } else { 0.0 };
                pres += d.artificial_viscosity * approach * fl / (0.5 * (rho_a + 1.0 / ib[l]) * (r2 + eta2));
            }
            let visc = visc_a * ib[l] * fl * r2 / (r2 + eta2);
            let (gx, gy) = (pres * dx + visc * du, pres * dy + visc * dv);
            (ca[l], cb[l]) = if !MOMENTUM_ONLY {
                let div = fl * (du * dx + dv * dy);
                let (mut ca, mut cb) = (mb[l] * div, qa.m * div);
                if EXTRA {
                    // As in [`continuity`].
                    let diffused = 2.0 * d.diffusion * (dynamic[l] - qa.rho_dynamic) * fl;
                    ca -= vb[l] * diffused;
                    cb += volume_a * diffused;
                }
                (ca, cb)
            } else if EXTRA {
                // r < radius: the kernel's inside branch.
                let w = kernel.w_inside(r);
                (vb[l] * w, volume_a * w)
            } else {
                (0.0, 0.0)
            };
            f[l] = fl;
            tx[l] = mb[l] * gx;
            ty[l] = mb[l] * gy;
            sx[l] = qa.m * gx;
            sy[l] = qa.m * gy;
        }
        for (out, v) in [
            (&mut *fs, f),
            (&mut *cas, ca),
            (&mut *cbs, cb),
            (&mut *txs, tx),
            (&mut *tys, ty),
            (&mut *sxs, sx),
            (&mut *sys, sy),
        ] {
            out[lanes.clone()].copy_from_slice(&v);
        }
    }
}

/// [`pair_terms`] compiled for AVX2 (four lanes instead of SSE2's two), for the machines that have it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pair_terms_avx2<K: SmoothingKernel, const MOMENTUM_ONLY: bool, const EXTRA: bool, const ARTIFICIAL: bool>(
    kernel: K,
    c: &RateInputs,
    qa: &Packed,
    near: &mut Near,
    n: usize,
) {
    pair_terms::<K, MOMENTUM_ONLY, EXTRA, ARTIFICIAL>(kernel, c, qa, near, n)
}

/// Whether the pair terms run in AVX2: where the machine has it, unless `SLOSH_NO_AVX2` is set (the
/// two give bitwise the same results, which a test checks through this switch).
#[cfg(target_arch = "x86_64")]
fn avx2() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| std::env::var_os("SLOSH_NO_AVX2").is_none() && std::is_x86_feature_detected!("avx2"))
}

/// The terms of one point's pairs: [`pair_terms`] with its constants set.
type PairTerms<K> = fn(K, &RateInputs, &Packed, &mut Near, usize);

/// The [`pair_terms`] for these inputs, in AVX2 where the machine has it.
fn pair_terms_for<K: SmoothingKernel, const MOMENTUM_ONLY: bool>(c: &RateInputs) -> PairTerms<K> {
    let extra = if MOMENTUM_ONLY { c.kernel_sum } else { c.dissipation.diffusion > 0.0 };
    let artificial = c.dissipation.artificial_viscosity > 0.0;
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY (of each call through the pointer): the machine has AVX2.
        return match (extra, artificial) {
            (false, false) => {
                |k, c, qa, near, n| unsafe { pair_terms_avx2::<K, MOMENTUM_ONLY, false, false>(k, c, qa, near, n) }
            }
            (false, true) => {
                |k, c, qa, near, n| unsafe { pair_terms_avx2::<K, MOMENTUM_ONLY, false, true>(k, c, qa, near, n) }
            }
            (true, false) => {
                |k, c, qa, near, n| unsafe { pair_terms_avx2::<K, MOMENTUM_ONLY, true, false>(k, c, qa, near, n) }
            }
            (true, true) => {
                |k, c, qa, near, n| unsafe { pair_terms_avx2::<K, MOMENTUM_ONLY, true, true>(k, c, qa, near, n) }
            }
        };
    }
    match (extra, artificial) {
        (false, false) => pair_terms::<K, MOMENTUM_ONLY, false, false>,
        (false, true) => pair_terms::<K, MOMENTUM_ONLY, false, true>,
        (true, false) => pair_terms::<K, MOMENTUM_ONLY, true, false>,
        (true, true) => pair_terms::<K, MOMENTUM_ONLY, true, true>,
    }
}

/// The pair loop over all points in cell order, rates in cell order; MOMENTUM_ONLY: without the
/// density rates, the pairs kept for [`continuity_over`].
fn pair_loop<K: SmoothingKernel, const MOMENTUM_ONLY: bool>(
    team: &Team,
    kernel: K,
    nb: &Neighbourhood,
    c: &RateInputs,
    work: &PairList,
    emit: impl FnMut(usize, Rate),
) -> u64 {
    let r2max = kernel.radius() * kernel.radius();
    let kernel_sum = MOMENTUM_ONLY && c.kernel_sum;
    let terms = pair_terms_for::<K, MOMENTUM_ONLY>(c);
    // Room for the pairs of a packed lattice, each once: π R² / (2 V) per point (14 at h = 1.5Δx,
    // 25 at 2Δx), half as many again for disorder, so the kept lists do not regrow. At most
    // MAX_RESERVED_PAIRS: a volume that is no lattice's (a ghost's density overflowed under an
    // absurd a_x) asked for 10¹⁷ bytes and aborted the process; the step fails on its values instead.
    let per_point = nb
        .packed
        .first()
        .map_or(0.0, |q| 1.5 * std::f64::consts::PI * r2max / (2.0 * q.volume()))
        .min(MAX_RESERVED_PAIRS);
    let swept = by_blocks(team, nb, work, emit, |_, points, sums, near, kept| {
        let first = points.start;
        if MOMENTUM_ONLY {
            let n = points.len();
            let pairs = (per_point * n as f64).ceil() as usize;
            for v in [&mut kept.ends, &mut kept.b] {
                v.clear();
            }
            kept.f.clear();
            kept.ends.reserve(n);
            kept.b.reserve(pairs);
            kept.f.reserve(pairs);
        }
        let mut pairs = 0u64;
        for a in points {
            let qa = &nb.packed[a];
            let (n, interactions) = near.gather(nb, qa, nb.fluid[a], &nb.cells.forward_stencil(a, qa.x, qa.y), r2max);
            pairs += interactions;
            terms(kernel, c, qa, near, n);
            // The sums in the pairs' order (in locals: an array of three went through the stack).
            // A ghost's sums are never read: written without a branch.
            let (mut r0, mut r1, mut r2) = (0.0, 0.0, 0.0);
            let (bs, cas, cbs) = (&near.b[..n], &near.ca[..n], &near.cb[..n]);
            let (txs, tys, sxs, sys) = (&near.tx[..n], &near.ty[..n], &near.sx[..n], &near.sy[..n]);
            for k in 0..n {
                r0 += cas[k];
                r1 += txs[k];
                r2 += tys[k];
                let rb = &mut sums[bs[k] as usize - first];
                rb[0] += cbs[k];
                rb[1] -= sxs[k];
                rb[2] -= sys[k];
            }
            if MOMENTUM_ONLY {
                kept.b.extend_from_slice(bs);
                kept.f.extend_from_slice(&near.f[..n]);
                kept.ends.push(kept.b.len() as u32);
            }
            if kernel_sum {
                r0 += qa.volume() * kernel.w(0.0);
            }
            let r = &mut sums[a - first];
            r[0] += r0;
            r[1] += r1;
            r[2] += r2;
        }
        pairs
    });
    swept.iter().sum()
}
