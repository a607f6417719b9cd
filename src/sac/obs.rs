//! The policy's observation built from the vision states of an episode: s_t, or s_t followed
//! by the previous frame's state with `sac.obs_history` (see [`crate::config::SacConfig`]).

use crate::vision::State;

/// Builds observations frame by frame; [`ObsHistory::reset`] at each episode start.
#[derive(Debug, Clone)]
pub struct ObsHistory {
    history: bool,
    prev: Option<[f32; 13]>,
}

impl ObsHistory {
    pub fn new(history: bool) -> Self {
        Self {
            history,
            prev: None,
        }
    }

    /// Forget the previous frame (a new episode).
    pub fn reset(&mut self) {
        self.prev = None;
    }

    /// The observation for state `s` after the states already [`ObsHistory::push`]ed:
    /// `[s]`, or `[s, previous]` with history (previous = `s` when there is none yet).
    pub fn obs(&self, s: &State) -> Vec<f32> {
        let mut o = s.0.to_vec();
        if self.history {
            o.extend_from_slice(self.prev.as_ref().unwrap_or(&s.0));
        }
        o
    }

    /// Record `s` as the latest seen state (frames where the line is lost are skipped, so
    /// "previous" is the last state seen).
    pub fn push(&mut self, s: &State) {
        self.prev = Some(s.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(v: f32) -> State {
        State([v; 13])
    }

    #[test]
    fn history_appends_the_previous_state_and_repeats_the_first() {
        let mut h = ObsHistory::new(true);
        assert_eq!(h.obs(&st(1.0)), vec![1.0; 26], "first frame: s_t twice");
        h.push(&st(1.0));
        let o = h.obs(&st(2.0));
        assert_eq!(o[..13], [2.0; 13]);
        assert_eq!(o[13..], [1.0; 13]);
        h.reset();
        assert_eq!(h.obs(&st(3.0)), vec![3.0; 26]);
    }

    #[test]
    fn without_history_the_observation_is_the_state() {
        let mut h = ObsHistory::new(false);
        h.push(&st(1.0));
        assert_eq!(h.obs(&st(2.0)), vec![2.0; 13]);
    }
}
