//! The screened winner search for the paper's L = 8 on x86-64 CPUs with AVX2 and FMA (almost
//! all since 2013), written with explicit vector instructions: one 8-lane register per block of
//! clusters, fused multiply-adds for the scores, and a compare plus move-mask to find the
//! survivors. The portable pass in the parent module is the reference; both return the same
//! winner, because each keeps every cluster within the proven margin of the lowest score (FMA
//! rounds once where the portable pass rounds twice, so the margin covers it too) and then
//! compares the survivors exactly, in the same [`nearest_survivor`].

use core::arch::x86_64::{__m256, _CMP_LE_OQ};

use pulp::x86::V3;

use super::{Lanes, MarginBound, nearest_survivor, single, single_at_least, survivor_words};
use crate::config::PAPER_INPUTS;

/// One search: the screen's blocks and scratch, the input, and the exact distance.
pub(super) struct Search<'a, D> {
    pub simd: V3,
    pub n_clusters: usize,
    pub columns: &'a [Lanes],
    pub norms: &'a [Lanes],
    pub scores: &'a mut [Lanes],
    pub x: &'a [f64; PAPER_INPUTS],
    pub bound: MarginBound,
    pub distance: D,
}

impl<D: Fn(usize) -> f64> pulp::NullaryFnOnce for Search<'_, D> {
    type Output = Option<usize>;

    #[expect(clippy::inline_always, reason = "pulp compiles it with AVX2 enabled only when inlined")]
    #[inline(always)]
    fn call(self) -> Option<usize> {
        let Self { simd, n_clusters, columns, norms, scores, x, bound, distance } = self;
        let (avx, fma) = (simd.avx, simd.fma);
        let halves: [[f64; 4]; 2] = [[x[0], x[1], x[2], x[3]], [x[4], x[5], x[6], x[7]]];
        let (low, high) = (pulp::cast(halves[0]), pulp::cast(halves[1]));
        let squares: [f64; 4] = pulp::cast(fma._mm256_fmadd_pd(low, low, avx._mm256_mul_pd(high, high)));
        let margin = bound.margin((squares[0] + squares[1]) + (squares[2] + squares[3]))?;
        // The limit is lowest ⊕ 2·margin in f32: the f32 sum rounds by at most 2⁻²⁴·|sum|, and
        // the margin is over 32 times that (|score| ≤ 2(‖x‖² + ‖w‖²)), so the limit is at least
        // lowest + margin and the comparisons keep every score the f64 margin keeps.
        let slack = avx._mm256_set1_ps(single_at_least(2.0 * margin));
        let x: [__m256; PAPER_INPUTS] = std::array::from_fn(|i| avx._mm256_set1_ps(single(x[i])));
        let two = avx._mm256_set1_ps(2.0);
        let mut lows = avx._mm256_set1_ps(f32::INFINITY);
        for ((block, norms), scores) in columns.chunks_exact(PAPER_INPUTS).zip(norms).zip(&mut *scores) {
            // Two chains of four, so the sum's latency is halved.
            let (mut even, mut odd) = (avx._mm256_setzero_ps(), avx._mm256_setzero_ps());
            for (pair, x) in block.chunks_exact(2).zip(x.chunks_exact(2)) {
                even = fma._mm256_fmadd_ps(x[0], pulp::cast(pair[0]), even);
                odd = fma._mm256_fmadd_ps(x[1], pulp::cast(pair[1]), odd);
            }
            // ‖w‖² − 2 x·w
            let score = fma._mm256_fnmadd_ps(two, avx._mm256_add_ps(even, odd), pulp::cast(*norms));
            *scores = pulp::cast(score);
            lows = avx._mm256_min_ps(lows, score);
        }
        // The lowest score in every lane: halves, then pairs, then neighbours.
        let lows = avx._mm256_min_ps(lows, avx._mm256_permute2f128_ps::<0x01>(lows, lows));
        let lows = avx._mm256_min_ps(lows, avx._mm256_permute_ps::<0b0100_1110>(lows));
        let lowest = avx._mm256_min_ps(lows, avx._mm256_permute_ps::<0b1011_0001>(lows));
        let limit = avx._mm256_add_ps(lowest, slack);
        let lanes = |block: &Lanes| {
            let kept = avx._mm256_cmp_ps::<_CMP_LE_OQ>(pulp::cast(*block), limit);
            // bits 0..8 only: never negative
            u64::from(avx._mm256_movemask_ps(kept).unsigned_abs())
        };
        Some(nearest_survivor(survivor_words(scores, lanes), n_clusters, distance))
    }
}
