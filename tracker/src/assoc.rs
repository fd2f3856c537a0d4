//! Association: which measured hand continues which track.
//!
//! Each track's filter predicts where its fingertip will be; measurements are assigned to
//! tracks by the exhaustive least-cost assignment (at most 8 × 8, so exhaustive is cheap)
//! that first matches as many pairs as possible within the gate and then minimises the sum
//! of image distances. Unmatched measurements start new tracks while there is room; a track
//! without a measurement coasts and is dropped after `max_missed` frames. Two hands that
//! cross keep their ids because each is matched to its own prediction, not to the nearest
//! last position.

/// Most tracks and measurements handled at once.
pub const MAX: usize = 8;

/// The best assignment: `assign[t] = Some(m)` matches track `t` with measurement `m`.
/// `cost[t][m]` is `None` outside the gate.
pub fn assign(
    cost: &[[Option<f32>; MAX]; MAX],
    tracks: usize,
    measurements: usize,
) -> [Option<usize>; MAX] {
    let mut best = ([None; MAX], 0usize, f32::INFINITY);
    let mut cur = [None; MAX];
    let mut used = [false; MAX];
    search(
        cost,
        tracks.min(MAX),
        measurements.min(MAX),
        0,
        &mut cur,
        &mut used,
        0,
        0.0,
        &mut best,
    );
    best.0
}

#[allow(clippy::too_many_arguments)]
fn search(
    cost: &[[Option<f32>; MAX]; MAX],
    tracks: usize,
    measurements: usize,
    t: usize,
    cur: &mut [Option<usize>; MAX],
    used: &mut [bool; MAX],
    matched: usize,
    sum: f32,
    best: &mut ([Option<usize>; MAX], usize, f32),
) {
    if t == tracks {
        if matched > best.1 || (matched == best.1 && sum < best.2) {
            *best = (*cur, matched, sum);
        }
        return;
    }
    // Leave track t unmatched.
    cur[t] = None;
    search(
        cost,
        tracks,
        measurements,
        t + 1,
        cur,
        used,
        matched,
        sum,
        best,
    );
    for m in 0..measurements {
        if used[m] {
            continue;
        }
        if let Some(c) = cost[t][m] {
            used[m] = true;
            cur[t] = Some(m);
            search(
                cost,
                tracks,
                measurements,
                t + 1,
                cur,
                used,
                matched + 1,
                sum + c,
                best,
            );
            used[m] = false;
            cur[t] = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignment_prefers_more_matches_then_lower_cost() {
        let mut cost = [[None; MAX]; MAX];
        // Track 0 is near both; track 1 only near measurement 0.
        cost[0][0] = Some(1.0);
        cost[0][1] = Some(2.0);
        cost[1][0] = Some(5.0);
        let a = assign(&cost, 2, 2);
        assert_eq!(a[0], Some(1));
        assert_eq!(a[1], Some(0));
        let mut cost = [[None; MAX]; MAX];
        cost[0][0] = Some(3.0);
        cost[0][1] = Some(1.0);
        cost[1][0] = Some(1.0);
        cost[1][1] = Some(3.0);
        let a = assign(&cost, 2, 2);
        assert_eq!((a[0], a[1]), (Some(1), Some(0)));
        assert_eq!(assign(&[[None; MAX]; MAX], 3, 3)[..3], [None, None, None]);
    }
}
