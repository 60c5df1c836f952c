//! Shared fixtures: a dense, literal reference implementation of DESIGN.md's learning core.

/// DESIGN.md's agent written as plainly as possible: dense traces, no flushing, sqrt distances.
pub struct Reference {
    pub w: Vec<Vec<f64>>,
    pub q: Vec<Vec<f64>>,
    pub e: Vec<Vec<f64>>,
    pub prev: Option<(usize, usize)>,
    pub eta: f64,
    pub alpha: f64,
    pub gamma: f64,
    pub lam: f64,
    pub bootstrap_on_failure: bool,
}

fn normalised(x: &[f64]) -> Vec<f64> {
    let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n == 0.0 { x.to_vec() } else { x.iter().map(|v| v / n).collect() }
}

fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for i in 1..v.len() {
        if v[i] > v[best] {
            best = i;
        }
    }
    best
}

impl Reference {
    pub fn winner(&self, x: &[f64]) -> usize {
        let xh = normalised(x);
        let dist = |w: &Vec<f64>| w.iter().zip(&xh).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        let mut best = 0;
        for j in 1..self.w.len() {
            if dist(&self.w[j]) < dist(&self.w[best]) {
                best = j;
            }
        }
        best
    }

    fn kohonen(&mut self, k: usize, x: &[f64]) {
        let xh = normalised(x);
        let moved: Vec<f64> = self.w[k].iter().zip(&xh).map(|(w, x)| w + self.eta * (x - w)).collect();
        let n = moved.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n > 0.0 {
            self.w[k] = moved.iter().map(|v| v / n).collect();
        }
    }

    fn update_q(&mut self, delta: f64) {
        for (qr, er) in self.q.iter_mut().zip(&self.e) {
            for (q, e) in qr.iter_mut().zip(er) {
                *q += self.alpha * delta * e;
            }
        }
    }

    pub fn step(&mut self, x: &[f64], r: f64) -> usize {
        let k = self.winner(x);
        let a = argmax(&self.q[k]);
        if let Some((kp, ap)) = self.prev {
            let maxq = self.q[k].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let delta = r + self.gamma * maxq - self.q[kp][ap];
            self.update_q(delta);
        }
        for row in &mut self.e {
            for e in row.iter_mut() {
                *e *= self.lam;
            }
        }
        self.e[k][a] = 1.0;
        self.kohonen(k, x);
        self.prev = Some((k, a));
        a
    }

    pub fn fail(&mut self, x: &[f64], r: f64) {
        let k = self.winner(x);
        if let Some((kp, ap)) = self.prev {
            let boot = if self.bootstrap_on_failure {
                self.gamma * self.q[k].iter().copied().fold(f64::NEG_INFINITY, f64::max)
            } else {
                0.0
            };
            let delta = r + boot - self.q[kp][ap];
            self.update_q(delta);
        }
        self.kohonen(k, x);
        for row in &mut self.e {
            row.fill(0.0);
        }
        self.prev = None;
    }
}

/// A deterministic stream of coded 8-sonar inputs in [-1, 1] (a tiny LCG; no RNG crate needed).
pub fn input_stream(seed: u64, len: usize, dims: usize) -> Vec<Vec<f64>> {
    let mut s = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
    (0..len)
        .map(|_| {
            (0..dims)
                .map(|_| {
                    s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                    ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
                })
                .collect()
        })
        .collect()
}
