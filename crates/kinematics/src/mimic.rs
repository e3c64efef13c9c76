//! Mimic relations: folding chains of mimic joints (`a` follows `b`, which follows `c`)
//! into one relation to the independent joint at the end of the chain, in time linear in
//! the number of joints whatever the chains' lengths.
//!
//! Both the scene-level setters ([`crate::JointIndex`]) and [`crate::Robot`] fold through
//! [`fold`]; each first turns its joints into indices `0..n` and checks what only it can
//! check (that a leader is a movable 1-DoF joint of the subtree, …).

/// A joint's mimic relation to the joint at index `leader`:
/// `q = multiplier · q_leader + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Relation {
    pub(crate) leader: usize,
    pub(crate) multiplier: f32,
    pub(crate) offset: f32,
}

impl Relation {
    /// This relation followed by the leader's own `next`: `q = m·(m₂·q₂ + o₂) + o`.
    fn then(self, next: Relation) -> Relation {
        Relation {
            leader: next.leader,
            multiplier: self.multiplier * next.multiplier,
            offset: self.offset + self.multiplier * next.offset,
        }
    }
}

/// Folds every chain: `direct[i]` is joint `i`'s own relation (`None`: independent), and
/// the result's `[i]` relates joint `i` to an independent joint. Every `leader` must be a
/// valid index.
///
/// Each joint is visited a bounded number of times (a walk up a chain stops at the first
/// joint already folded), so the cost is linear in `direct.len()`.
///
/// # Errors
/// The index of a joint on a cycle of mimic relations.
pub(crate) fn fold(direct: &[Option<Relation>]) -> Result<Vec<Option<Relation>>, usize> {
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        Unvisited,
        OnPath,
        Done,
    }
    let mut state = vec![State::Unvisited; direct.len()];
    let mut folded: Vec<Option<Relation>> = vec![None; direct.len()];
    let mut path = Vec::new();
    for start in 0..direct.len() {
        // Walk up to an independent joint or one already folded.
        let mut cur = start;
        while state[cur] == State::Unvisited {
            let Some(r) = direct[cur] else {
                state[cur] = State::Done;
                break;
            };
            state[cur] = State::OnPath;
            path.push(cur);
            cur = r.leader;
        }
        if state[cur] == State::OnPath {
            return Err(cur);
        }
        // Unwind: each joint's relation, composed with its leader's folded one.
        while let Some(j) = path.pop() {
            let Some(own) = direct[j] else {
                continue;
            };
            folded[j] = Some(match folded[own.leader] {
                Some(up) => own.then(up),
                None => own,
            });
            state[j] = State::Done;
        }
    }
    Ok(folded)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(leader: usize, multiplier: f32, offset: f32) -> Option<Relation> {
        Some(Relation {
            leader,
            multiplier,
            offset,
        })
    }

    #[test]
    fn chains_fold_to_their_independent_joint() {
        // 3 → 1 → 0, 2 independent, 4 → 3: q1 = 2 q0 + 1, q3 = −q1 + 0.5 = −2 q0 − 0.5,
        // q4 = 3 q3 = −6 q0 − 1.5.
        let direct = [
            None,
            rel(0, 2.0, 1.0),
            None,
            rel(1, -1.0, 0.5),
            rel(3, 3.0, 0.0),
        ];
        let f = fold(&direct).unwrap();
        assert_eq!(f[0], None);
        assert_eq!(f[2], None);
        assert_eq!(f[1], rel(0, 2.0, 1.0));
        assert_eq!(f[3], rel(0, -2.0, -0.5));
        assert_eq!(f[4], rel(0, -6.0, -1.5));
    }

    #[test]
    fn cycles_are_found() {
        let direct = [None, rel(2, 1.0, 0.0), rel(3, 1.0, 0.0), rel(1, 1.0, 0.0)];
        let at = fold(&direct).unwrap_err();
        assert!((1..4).contains(&at));
        assert!(
            fold(&[rel(0, 1.0, 0.0)]).is_err(),
            "a joint mimicking itself"
        );
    }

    #[test]
    fn a_long_chain_folds_in_linear_time_and_exactly() {
        // Joint k follows joint k − 1 with offset 1/64 (exact in f32): q_k = q_0 + k/64.
        // Listed leader-last so every walk starts at the far end of the chain.
        let n = 200_000;
        let direct: Vec<_> = (0..n)
            .map(|i| {
                if i == n - 1 {
                    None
                } else {
                    rel(i + 1, 1.0, 1.0 / 64.0)
                }
            })
            .collect();
        let f = fold(&direct).unwrap();
        for (i, r) in f.iter().enumerate().take(n - 1) {
            let r = r.unwrap();
            assert_eq!(r.leader, n - 1);
            assert_eq!(r.multiplier, 1.0);
            assert_eq!(r.offset, (n - 1 - i) as f32 / 64.0, "joint {i}");
        }
    }
}
