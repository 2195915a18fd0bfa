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

use super::kernel::{Kernel, SmoothingKernel};
use super::neighbourhood::{Neighbourhood, Packed};
use super::particles::Particles;
use super::team::Team;
use std::ops::Range;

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

/// The interacting pairs of one evaluation and their kernel-gradient factors, kept so that a second
/// pass at the same positions (the continuity pass of the symplectic-Euler step) needs no
/// neighbour search, square root or kernel: per block, in loop order.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    blocks: Vec<PairBlock>,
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
/// With [`Terms::Momentum`], the pairs are kept for [`continuity_over`].
pub fn rates(
    team: &Team,
    nb: &Neighbourhood,
    fluid: &Particles,
    c: &RateInputs,
    terms: Terms,
) -> (Vec<f64>, u64, Option<PairList>) {
    // One monomorphised loop per kernel and set of terms: no per-pair test of what to compute.
    let (rates, pairs, list) = match (c.kernel, terms) {
        (Kernel::Spiky(k), Terms::All) => pair_loop::<_, false>(team, k, nb, c),
        (Kernel::Wendland(k), Terms::All) => pair_loop::<_, false>(team, k, nb, c),
        (Kernel::Spiky(k), Terms::Momentum) => pair_loop::<_, true>(team, k, nb, c),
        (Kernel::Wendland(k), Terms::Momentum) => pair_loop::<_, true>(team, k, nb, c),
    };
    let n = fluid.len();
    let mut out = vec![0.0; 3 * n];
    for (i, r) in in_fluid_order(nb, &rates) {
        (out[i], out[n + i], out[2 * n + i]) = (r[0], r[1] + c.body.0, r[2] + c.body.1);
    }
    (out, pairs, list)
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
    let (rates, _) = by_blocks(team, nb, |block, points, sums| {
        let kept = &list.blocks[block];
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
                if nb.fluid[b] {
                    sums[b - first][0] += cb;
                }
            }
            if nb.fluid[a] {
                sums[a - first][0] += drho;
            }
            start = end as usize;
        }
    });
    let mut drho = vec![0.0; fluid.len()];
    for (i, r) in in_fluid_order(nb, &rates) {
        drho[i] = r[0];
    }
    drho
}

/// The fluid particles' rates of `rates` (in cell order), each with its particle's index.
fn in_fluid_order<'a>(nb: &'a Neighbourhood, rates: &'a [Rate]) -> impl Iterator<Item = (usize, &'a Rate)> {
    rates.iter().zip(&nb.fluid).zip(&nb.mirror).filter(|&((_, &f), _)| f).map(|((r, _), m)| (m.source as usize, r))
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

/// Runs `sweep(block, points, sums)` for every block of the neighbourhood's cell list (see
/// [`CellList::block_bounds`](super::cell_list::CellList::block_bounds)), one task of the `team` each:
/// `points` are the block's sorted positions, and `sums` holds the block's points and then the next
/// block's (its spill), from `points.start` on; then adds each block's spill to the next block.
/// Returns the rates of all points in cell order, and what each sweep returned.
fn by_blocks<T: Send>(
    team: &Team,
    nb: &Neighbourhood,
    sweep: impl Fn(usize, Range<usize>, &mut [Rate]) -> T + Sync,
) -> (Vec<Rate>, Vec<T>) {
    let bounds = nb.cells.block_bounds();
    let blocks = bounds.len() - 1;
    let swept: Vec<(Vec<Rate>, Vec<Rate>, T)> = team.map(blocks, |block| {
        // One buffer for both, so that a sum needs no test of which it falls in.
        let mut own = vec![[0.0; 3]; bounds[(block + 2).min(blocks)] - bounds[block]];
        let t = sweep(block, bounds[block]..bounds[block + 1], &mut own);
        let spill = own.split_off(bounds[block + 1] - bounds[block]);
        (own, spill, t)
    });
    let mut rates = Vec::with_capacity(nb.packed.len());
    let mut results = Vec::with_capacity(blocks);
    let mut below: Vec<Rate> = Vec::new();
    for (own, spill, t) in swept {
        rates.extend(
            own.iter()
                .zip(below.iter().chain(std::iter::repeat(&[0.0; 3])))
                .map(|(r, s)| [r[0] + s[0], r[1] + s[1], r[2] + s[2]]),
        );
        results.push(t);
        below = spill;
    }
    (rates, results)
}

/// The most pairs per point a kept list reserves room for: 85 at delta's largest h = 3Δx (R = 6Δx),
/// half as many again for disorder included; NaN reserves this many too.
const MAX_RESERVED_PAIRS: f64 = 256.0;

/// The pair loop over all points in cell order, rates in cell order; MOMENTUM_ONLY: without the
/// density rates, the pairs kept for [`continuity_over`].
fn pair_loop<K: SmoothingKernel, const MOMENTUM_ONLY: bool>(
    team: &Team,
    kernel: K,
    nb: &Neighbourhood,
    c: &RateInputs,
) -> (Vec<Rate>, u64, Option<PairList>) {
    let r2max = kernel.radius() * kernel.radius();
    let eta2 = 0.01 * kernel.h() * kernel.h();
    let two_mu = 2.0 * c.viscosity;
    let d = c.dissipation;
    let artificial = d.artificial_viscosity > 0.0;
    let kernel_sum = MOMENTUM_ONLY && c.kernel_sum;
    // Room for the pairs of a packed lattice, each once: π R² / (2 V) per point (14 at h = 1.5Δx,
    // 25 at 2Δx), half as many again for disorder, so the kept lists do not regrow. At most
    // MAX_RESERVED_PAIRS: a volume that is no lattice's (a ghost's density overflowed under an
    // absurd a_x) asked for 10¹⁷ bytes and aborted the process; the step fails on its values instead.
    let per_point = nb
        .packed
        .first()
        .map_or(0.0, |q| 1.5 * std::f64::consts::PI * r2max / (2.0 * q.volume()))
        .min(MAX_RESERVED_PAIRS);
    let (rates, swept) = by_blocks(team, nb, |_, points, sums| {
        let first = points.start;
        let mut kept = PairBlock::default();
        if MOMENTUM_ONLY {
            let n = points.len();
            let pairs = (per_point * n as f64).ceil() as usize;
            (kept.ends, kept.b, kept.f) = (Vec::with_capacity(n), Vec::with_capacity(pairs), Vec::with_capacity(pairs));
        }
        let mut pairs = 0u64;
        for a in points {
            let qa = &nb.packed[a];
            let fa = nb.fluid[a];
            let (mut ra, visc_a) = ([0.0; 3], two_mu * qa.inv_rho);
            for range in nb.cells.forward_stencil(a, qa.x, qa.y) {
                let start = range.start;
                for (offset, (qb, &fb)) in nb.packed[range.clone()].iter().zip(&nb.fluid[range]).enumerate() {
                    let b = start + offset;
                    // Ghosts do not interact with each other.
                    if !(fa || fb) {
                        continue;
                    }
                    let (dx, dy) = (qa.x - qb.x, qa.y - qb.y);
                    let r2 = dx * dx + dy * dy;
                    // r2 == 0: a ghost exactly on its particle, no direction.
                    if r2 >= r2max || r2 == 0.0 {
                        continue;
                    }
                    let r = r2.sqrt();
                    let f = kernel.grad_factor(r);
                    let (du, dv) = (qa.u - qb.u, qa.v - qb.v);
                    let mut pres = -(qa.p_over_rho2 + qb.p_over_rho2) * f;
                    let ux = du * dx + dv * dy;
                    if artificial {
                        // Approaching pairs only, without a branch on the pair (it would be unpredictable).
                        pres += d.artificial_viscosity * ux.min(0.0) * f / (0.5 * (qa.rho() + qb.rho()) * (r2 + eta2));
                    }
                    let visc = visc_a * qb.inv_rho * f * r2 / (r2 + eta2);
                    let (gx, gy) = (pres * dx + visc * du, pres * dy + visc * dv);
                    let (ca, cb) = match (MOMENTUM_ONLY, kernel_sum) {
                        (false, _) => continuity(qa, qb, f, c, 1.0),
                        (true, true) => {
                            let w = kernel.w(r);
                            (qb.volume() * w, qa.volume() * w)
                        }
                        (true, false) => (0.0, 0.0),
                    };
                    ra[0] += ca;
                    ra[1] += qb.m * gx;
                    ra[2] += qb.m * gy;
                    if fb {
                        let rb = &mut sums[b - first];
                        rb[0] += cb;
                        rb[1] -= qa.m * gx;
                        rb[2] -= qa.m * gy;
                    }
                    if MOMENTUM_ONLY {
                        kept.b.push(b as u32);
                        kept.f.push(f);
                    }
                    pairs += fa as u64 + fb as u64;
                }
            }
            if MOMENTUM_ONLY {
                kept.ends.push(kept.b.len() as u32);
            }
            if fa {
                if kernel_sum {
                    ra[0] += qa.volume() * kernel.w(0.0);
                }
                let r = &mut sums[a - first];
                r[0] += ra[0];
                r[1] += ra[1];
                r[2] += ra[2];
            }
        }
        (pairs, kept)
    });
    let pairs = swept.iter().map(|s| s.0).sum();
    (rates, pairs, MOMENTUM_ONLY.then(|| PairList { blocks: swept.into_iter().map(|s| s.1).collect() }))
}
