//! Replay buffer: flat preallocated f32 storage, O(1) insert (ring), seeded uniform sampling.
//!
//! One transition (s, a, r, s', done) is 13 + 6 + 1 + 13 + 1 = 34 f32 = 136 bytes, so the
//! paper's 2e6 buffer takes 272 MB (allocated zeroed up front, pages touched as it fills);
//! `configs/fast.toml`'s 2e5 takes 27 MB. With `sac.obs_history` an observation is 26 f32
//! (60 f32 = 240 bytes per transition).

use rand::Rng;
use std::io::{Read, Write};

use crate::sac::action::ACT;
/// The paper's observation: the 13-dim state.
pub use crate::vision::STATE_DIM as OBS;
/// f32 values per transition with `obs` observation values.
pub const fn stride(obs: usize) -> usize {
    obs + ACT + 1 + obs + 1
}
/// Bytes per transition of the paper's observation.
pub const BYTES_PER_TRANSITION: usize = stride(OBS) * 4;

/// A minibatch in row-major host buffers, ready to upload as tensors.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    pub obs: Vec<f32>,
    pub act: Vec<f32>,
    pub rew: Vec<f32>,
    pub next: Vec<f32>,
    /// 1.0 where the transition ended the episode for real (goal or off the line), 0.0 else
    /// (including time-limit cuts, which bootstrap).
    pub done: Vec<f32>,
    pub len: usize,
}

/// What [`Replay::undo`] restores: (len, head) at [`Replay::begin_undo`], and each row
/// overwritten since (index, old contents).
type UndoLog = (usize, usize, Vec<(usize, Vec<f32>)>);

/// Ring buffer of transitions.
#[derive(Debug, Clone)]
pub struct Replay {
    data: Vec<f32>,
    /// Observation values per state (13, or 26 with `sac.obs_history`).
    obs: usize,
    capacity: usize,
    len: usize,
    head: usize,
    /// Undo log since [`Replay::begin_undo`].
    undo: Option<UndoLog>,
}

impl Replay {
    /// An empty buffer of `capacity` transitions with `obs`-value observations.
    pub fn new(capacity: usize, obs: usize) -> Self {
        Self {
            data: vec![0.0; capacity * stride(obs)],
            obs,
            capacity,
            len: 0,
            head: 0,
            undo: None,
        }
    }

    /// Start recording what pushes change, so that [`Replay::undo`] can restore this state
    /// (used to drop a partial episode on Ctrl-C).
    pub fn begin_undo(&mut self) {
        self.undo = Some((self.len, self.head, Vec::new()));
    }

    /// Restore the state of the last [`Replay::begin_undo`] (no-op without one).
    pub fn undo(&mut self) {
        let st = stride(self.obs);
        if let Some((len, head, rows)) = self.undo.take() {
            for (i, row) in rows.into_iter().rev() {
                self.data[i * st..(i + 1) * st].copy_from_slice(&row);
            }
            self.len = len;
            self.head = head;
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Insert one transition, overwriting the oldest when full. `obs` and `next` have the
    /// buffer's observation width (panics otherwise: a programming error).
    pub fn push(&mut self, obs: &[f32], act: &[f32; ACT], rew: f32, next: &[f32], done: bool) {
        let (o, st) = (self.obs, stride(self.obs));
        assert!(obs.len() == o && next.len() == o, "observation width");
        let row = &mut self.data[self.head * st..(self.head + 1) * st];
        if let Some((_, _, log)) = &mut self.undo
            && self.len == self.capacity
        {
            log.push((self.head, row.to_vec()));
        }
        row[..o].copy_from_slice(obs);
        row[o..o + ACT].copy_from_slice(act);
        row[o + ACT] = rew;
        row[o + ACT + 1..o + ACT + 1 + o].copy_from_slice(next);
        row[st - 1] = done as u8 as f32;
        self.head = (self.head + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Sample `n` transitions uniformly (with replacement) into `out`.
    pub fn sample<R: Rng>(&self, n: usize, rng: &mut R, out: &mut Batch) {
        assert!(self.len > 0, "sampling an empty replay buffer");
        out.obs.clear();
        out.act.clear();
        out.rew.clear();
        out.next.clear();
        out.done.clear();
        let (o, st) = (self.obs, stride(self.obs));
        for _ in 0..n {
            let i = rng.random_range(0..self.len);
            let row = &self.data[i * st..(i + 1) * st];
            out.obs.extend_from_slice(&row[..o]);
            out.act.extend_from_slice(&row[o..o + ACT]);
            out.rew.push(row[o + ACT]);
            out.next
                .extend_from_slice(&row[o + ACT + 1..o + ACT + 1 + o]);
            out.done.push(row[st - 1]);
        }
        out.len = n;
    }

    /// A full buffer of synthetic transitions (uniform states and actions in [-1, 1], rewards
    /// in [0, 1), 5 % terminal) for benches and tests of the update, seeded.
    pub fn random(capacity: usize, rng: &mut impl Rng) -> Self {
        let mut r = Self::new(capacity, OBS);
        for _ in 0..capacity {
            let o: [f32; OBS] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let a: [f32; ACT] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            r.push(
                &o,
                &a,
                rng.random_range(0.0..1.0),
                &o,
                rng.random_bool(0.05),
            );
        }
        r
    }

    /// Serialise (header: capacity, len, head as u64 LE; then the used f32 rows).
    pub fn write_to(&self, w: &mut impl Write) -> std::io::Result<()> {
        for v in [self.capacity as u64, self.len as u64, self.head as u64] {
            w.write_all(&v.to_le_bytes())?;
        }
        let used = &self.data[..self.len * stride(self.obs)];
        let mut buf = Vec::with_capacity(used.len() * 4);
        for v in used {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&buf)
    }

    /// Read what [`Replay::write_to`] wrote; the capacity must match the configured one, and
    /// the file's size the observation width `obs`.
    pub fn read_from(r: &mut impl Read, capacity: usize, obs: usize) -> std::io::Result<Self> {
        let mut h = [0u8; 8];
        let mut next = || -> std::io::Result<u64> {
            r.read_exact(&mut h)?;
            Ok(u64::from_le_bytes(h))
        };
        let (cap, len, head) = (next()? as usize, next()? as usize, next()? as usize);
        if cap != capacity || len > cap || head >= cap.max(1) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "replay buffer header: capacity {cap} (config {capacity}), len {len}, head {head}"
                ),
            ));
        }
        let mut out = Self::new(capacity, obs);
        let mut bytes = vec![0u8; len * stride(obs) * 4];
        r.read_exact(&mut bytes)?;
        if r.read(&mut [0u8; 1])? != 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("replay buffer longer than {len} transitions of {obs}-value states"),
            ));
        }
        for (d, c) in out.data.iter_mut().zip(bytes.chunks_exact(4)) {
            *d = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        }
        out.len = len;
        out.head = head;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn ring_overwrites_the_oldest_and_sampling_is_seeded() {
        let mut r = Replay::new(3, OBS);
        for k in 0..5 {
            let o = [k as f32; OBS];
            r.push(&o, &[0.0; ACT], k as f32, &o, k == 4);
        }
        assert_eq!(r.len(), 3);
        let mut b1 = Batch::default();
        let mut b2 = Batch::default();
        r.sample(64, &mut rand::rngs::StdRng::seed_from_u64(9), &mut b1);
        r.sample(64, &mut rand::rngs::StdRng::seed_from_u64(9), &mut b2);
        assert_eq!(b1.rew, b2.rew);
        // Only transitions 2, 3, 4 remain.
        assert!(b1.rew.iter().all(|&x| (2.0..=4.0).contains(&x)));
        assert!(
            b1.rew
                .iter()
                .zip(&b1.done)
                .all(|(r, d)| (*d == 1.0) == (*r == 4.0))
        );
    }

    #[test]
    fn undo_restores_the_buffer_also_after_it_wrapped() {
        let fill = |r: &mut Replay, from: usize, to: usize| {
            for k in from..to {
                r.push(&[k as f32; OBS], &[0.0; ACT], k as f32, &[0.0; OBS], false);
            }
        };
        let mut r = Replay::new(4, OBS);
        fill(&mut r, 0, 3);
        let before = r.clone();
        r.begin_undo();
        fill(&mut r, 3, 9); // fills, then wraps and overwrites everything
        r.undo();
        assert_eq!((r.len, r.head), (before.len, before.head));
        assert_eq!(r.data[..3 * stride(OBS)], before.data[..3 * stride(OBS)]);
        let mut buf = (Vec::new(), Vec::new());
        r.write_to(&mut buf.0).unwrap();
        before.write_to(&mut buf.1).unwrap();
        assert_eq!(
            buf.0, buf.1,
            "the saved buffer is the one before the dropped pushes"
        );
    }

    #[test]
    fn a_transition_is_136_bytes_so_the_papers_buffer_is_272_mb() {
        assert_eq!(BYTES_PER_TRANSITION, 136);
        assert_eq!(2_000_000 * BYTES_PER_TRANSITION, 272_000_000);
    }

    #[test]
    fn serialisation_round_trips_exactly() {
        let mut r = Replay::new(10, OBS);
        for k in 0..7 {
            r.push(
                &[k as f32 * 0.1; OBS],
                &[0.5; ACT],
                -1.25 * k as f32,
                &[1.0; OBS],
                false,
            );
        }
        let mut buf = Vec::new();
        r.write_to(&mut buf).unwrap();
        let back = Replay::read_from(&mut buf.as_slice(), 10, OBS).unwrap();
        assert_eq!(back.data, r.data);
        assert_eq!((back.len, back.head), (r.len, r.head));
        assert!(
            Replay::read_from(&mut &buf[..buf.len() - 3], 10, OBS).is_err(),
            "truncated file"
        );
        assert!(
            Replay::read_from(&mut buf.as_slice(), 11, OBS).is_err(),
            "capacity mismatch"
        );
        assert!(
            Replay::read_from(&mut buf.as_slice(), 10, 26).is_err(),
            "a 13-value buffer read as 26-value (obs_history) states"
        );
    }
}
