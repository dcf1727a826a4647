//! Neural delays as FIFOs of sensor samples.
//!
//! A [`DelayLine`] holds the last samples of a group of sensor signals, one per simulation
//! step of `h` seconds, and returns them as they were `d` seconds ago. When `d` is a whole
//! number of steps the value is that sample exactly; between samples it is interpolated
//! linearly (so the hip's 5 ms at h = 2 ms is exactly 5 ms for a signal that changes
//! linearly over the step, rather than rounded to 4 or 6 ms). Before the line has filled,
//! the oldest sample stands for the past (the run starts from a steady history).

/// A FIFO of `K` sensor signals with a fixed delay (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct DelayLine<const K: usize> {
    /// Ring buffer of samples; `head` is the newest.
    buf: Vec<[f64; K]>,
    head: usize,
    /// Samples pushed so far (saturates at the buffer length).
    filled: usize,
    /// Whole steps of delay.
    steps: usize,
    /// Fraction of one more step, 0 ≤ frac < 1.
    frac: f64,
}

impl<const K: usize> DelayLine<K> {
    /// A line delaying by `delay_s` at timestep `h_s` (both > 0; `delay_s` ≥ 0).
    pub fn new(delay_s: f64, h_s: f64) -> Self {
        let n = delay_s / h_s;
        // a delay within 1e-9 steps of a whole number is that number (5 ms / 1 ms)
        let whole = n.round();
        let (steps, frac) = if (n - whole).abs() < 1e-9 {
            (whole as usize, 0.0)
        } else {
            (n.floor() as usize, n - n.floor())
        };
        DelayLine {
            buf: vec![[0.0; K]; steps + 2],
            head: 0,
            filled: 0,
            steps,
            frac,
        }
    }

    /// Whole steps and fraction of a step of the delay.
    pub fn delay_steps(&self) -> (usize, f64) {
        (self.steps, self.frac)
    }

    /// Pushes the newest sample.
    pub fn push(&mut self, x: [f64; K]) {
        if self.filled == 0 {
            // a steady history: the first sample stands for the past
            self.buf.fill(x);
            self.head = 0;
            self.filled = 1;
            return;
        }
        self.head = (self.head + 1) % self.buf.len();
        self.buf[self.head] = x;
        self.filled = (self.filled + 1).min(self.buf.len());
    }

    /// The sample `k` steps before the newest.
    fn back(&self, k: usize) -> &[f64; K] {
        let n = self.buf.len();
        &self.buf[(self.head + n - k) % n]
    }

    /// The signals as they were the delay ago (zeros before the first push).
    pub fn delayed(&self) -> [f64; K] {
        let a = self.back(self.steps);
        if self.frac == 0.0 {
            return *a;
        }
        let b = self.back(self.steps + 1);
        std::array::from_fn(|j| a[j] + self.frac * (b[j] - a[j]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_whole_step_delay_returns_the_sample_that_many_steps_back() {
        let h = 0.002;
        let mut d = DelayLine::<1>::new(0.010, h);
        assert_eq!(d.delay_steps(), (5, 0.0));
        for n in 0..20 {
            d.push([n as f64]);
            let expect = (n as f64 - 5.0).max(0.0);
            assert_eq!(d.delayed(), [expect], "step {n}");
        }
    }

    #[test]
    fn a_zero_delay_is_the_newest_sample() {
        let mut d = DelayLine::<2>::new(0.0, 0.002);
        d.push([1.0, 2.0]);
        d.push([3.0, 4.0]);
        assert_eq!(d.delayed(), [3.0, 4.0]);
    }

    #[test]
    fn a_fractional_delay_is_exact_for_a_linear_signal() {
        // 5 ms at 2 ms steps: 2.5 steps back; the signal is t itself
        let h = 0.002;
        let mut d = DelayLine::<1>::new(0.005, h);
        assert_eq!(d.delay_steps().0, 2);
        assert!((d.delay_steps().1 - 0.5).abs() < 1e-12);
        for n in 0..30 {
            let t = n as f64 * h;
            d.push([t]);
            if n >= 3 {
                assert!((d.delayed()[0] - (t - 0.005)).abs() < 1e-15, "step {n}");
            }
        }
    }
}
