//! The deployment as a point of R^n: K interior knots at fixed times, every tube's extension
//! and rotation input at each, with the constraints built in.

use crate::model::Robot;
use crate::model::{Configuration, Rotation};
use crate::model::{Deployment, Waypoint};

use super::settings::OptimizeSettings;

/// Scale of the extension variables: a unit step changes an interval's weight by this much
/// (rotations are in radians), so that one step size suits both.
const EXTENSION_SCALE: f64 = 0.2;

/// How a point x ∈ R^n of the search becomes a deployment from `start` (t = 0) to `target`
/// (t = 1, exactly) through K interior waypoints at t_j = j/(K + 1).
///
/// - **Extensions**, insertion only (the default): tube i moves from a_i to b_i in K + 1
///   intervals with weights w_ij = max(0, 1 + 0.2·x_ij), e_i(t_j) = a_i + (b_i − a_i)·W_ij with
///   W_ij the cumulative share of the weights (equal shares, the linear insertion, if all are
///   0). So extensions are monotone and within [a_i, b_i] ⊂ [0, length] by construction, and
///   a tube can stop or wait exactly (a weight of 0). Without `insertion_only`:
///   e_i(t_j) = clamp(a_i + (b_i − a_i)·t_j + ℓ_i·x_ij, 0, length_i), ℓ_i = max(|b_i − a_i|, 1 mm).
/// - **Rotations**: the input of tube i at t_j (j = 0..K: the start's too, when it is free)
///   is the straight line from start to target plus an offset, δ_ij = x_ij, or
///   δ_ij = X·tanh(x_ij / X) with `max_rotation_excursion` X, so |δ| < X. Tubes in
///   `fixed_rotation` stay on the line.
///
/// x = 0 is the all-together deployment (linear extensions, rotations on the line).
#[derive(Debug, Clone)]
pub struct Parametrisation {
    start: Configuration,
    target: Configuration,
    knots: usize,
    /// Tubes whose extension moves.
    moving: Vec<usize>,
    /// Tubes whose rotation is free.
    turning: Vec<usize>,
    /// Whether the start's rotation is a variable.
    free_start: bool,
    insertion_only: bool,
    excursion: Option<f64>,
    lengths: Vec<f64>,
}

impl Parametrisation {
    /// The parametrisation of `settings` between `start` and `target` (both valid for
    /// `robot`, with the same rotation input); `free_start` makes the start's rotation a
    /// variable (it is irrelevant to the shape at t = 0, where every tube is retracted).
    pub fn new(
        robot: &Robot,
        start: &Configuration,
        target: &Configuration,
        free_start: bool,
        settings: &OptimizeSettings,
    ) -> Self {
        let n = robot.len();
        let moving = (0..n)
            .filter(|&i| start.extension[i] != target.extension[i])
            .collect();
        let turning = (0..n)
            .filter(|i| !settings.fixed_rotation.contains(&(i + 1)))
            .collect();
        Parametrisation {
            start: start.clone(),
            target: target.clone(),
            knots: settings.knots,
            moving,
            turning,
            free_start,
            insertion_only: settings.insertion_only,
            excursion: settings.max_rotation_excursion,
            lengths: robot.tubes().iter().map(|t| t.length).collect(),
        }
    }

    /// Variables per moving extension.
    fn per_extension(&self) -> usize {
        if self.insertion_only {
            self.knots + 1
        } else {
            self.knots
        }
    }

    /// Variables per free rotation.
    fn per_rotation(&self) -> usize {
        self.knots + usize::from(self.free_start)
    }

    /// n, the number of variables.
    pub fn dimension(&self) -> usize {
        self.moving.len() * self.per_extension() + self.turning.len() * self.per_rotation()
    }

    /// The number of extension variables, which come first (the rotations follow).
    pub fn extension_variables(&self) -> usize {
        self.moving.len() * self.per_extension()
    }

    /// Knot times t_0 = 0, t_j = j/(K + 1), t_{K+1} = 1.
    pub fn times(&self) -> Vec<f64> {
        let k = self.knots;
        (0..=k + 1)
            .map(|j| {
                if j == k + 1 {
                    1.0
                } else {
                    j as f64 / (k + 1) as f64
                }
            })
            .collect()
    }

    /// Extensions at every knot, [j][i], from the extension variables.
    fn extensions(&self, x: &[f64], times: &[f64]) -> Vec<Vec<f64>> {
        let (a, b) = (&self.start.extension, &self.target.extension);
        let mut ext: Vec<Vec<f64>> = times.iter().map(|_| a.clone()).collect();
        let last = times.len() - 1;
        ext[last].clone_from(b);
        let per = self.per_extension();
        for (v, &i) in self.moving.iter().enumerate() {
            let xs = &x[v * per..(v + 1) * per];
            if self.insertion_only {
                let w: Vec<f64> = xs
                    .iter()
                    .map(|z| (1.0 + EXTENSION_SCALE * z).max(0.0))
                    .collect();
                let total: f64 = w.iter().sum();
                let mut acc = 0.0;
                for j in 1..last {
                    let share = if total > 0.0 {
                        acc += w[j - 1];
                        (acc / total).min(1.0)
                    } else {
                        times[j]
                    };
                    ext[j][i] = a[i] + (b[i] - a[i]) * share;
                }
            } else {
                let scale = (b[i] - a[i]).abs().max(1e-3);
                for j in 1..last {
                    let line = a[i] + (b[i] - a[i]) * times[j];
                    ext[j][i] = (line + scale * xs[j - 1]).clamp(0.0, self.lengths[i]);
                }
            }
        }
        ext
    }

    /// Rotation inputs at every knot, [j][i], from the rotation variables at `x[offset..]`.
    fn rotations(&self, x: &[f64], times: &[f64]) -> Vec<Vec<f64>> {
        let (a, b) = (self.start.rotation.values(), self.target.rotation.values());
        let last = times.len() - 1;
        let mut rot: Vec<Vec<f64>> = times
            .iter()
            .map(|&t| a.iter().zip(b).map(|(p, q)| p + (q - p) * t).collect())
            .collect();
        rot[0] = a.to_vec();
        rot[last] = b.to_vec();
        let per = self.per_rotation();
        let first = usize::from(!self.free_start);
        let offset = self.moving.len() * self.per_extension();
        for (v, &i) in self.turning.iter().enumerate() {
            let xs = &x[offset + v * per..offset + (v + 1) * per];
            for (z, row) in xs.iter().zip(&mut rot[first..last]) {
                row[i] += match self.excursion {
                    Some(cap) => cap * (z / cap).tanh(),
                    None => *z,
                };
            }
        }
        rot
    }

    /// The same parametrisation with `knots` interior waypoints.
    pub fn with_knots(&self, knots: usize) -> Self {
        Parametrisation {
            knots,
            ..self.clone()
        }
    }

    /// The point of this parametrisation whose deployment passes through the joint values of
    /// `coarse`'s deployment of `x` at this one's knot times: the same deployment when the
    /// coarse knot times are among these (K = 2K' + 1), else its interpolation.
    pub fn lift(&self, coarse: &Parametrisation, x: &[f64]) -> Vec<f64> {
        let d = coarse.deployment(x, 1, 2);
        let times = self.times();
        let at: Vec<_> = times.iter().map(|&t| d.configuration_at(t)).collect();
        let (a, b) = (&self.start.extension, &self.target.extension);
        let mut out = Vec::with_capacity(self.dimension());
        for &i in &self.moving {
            let share = |j: usize| (at[j].extension[i] - a[i]) / (b[i] - a[i]);
            if self.insertion_only {
                let n = (self.knots + 1) as f64;
                for j in 0..=self.knots {
                    let w = (share(j + 1) - share(j)) * n;
                    out.push((w - 1.0) / EXTENSION_SCALE);
                }
            } else {
                let scale = (b[i] - a[i]).abs().max(1e-3);
                for (j, &t) in times.iter().enumerate().take(self.knots + 1).skip(1) {
                    out.push((at[j].extension[i] - (a[i] + (b[i] - a[i]) * t)) / scale);
                }
            }
        }
        let (ra, rb) = (self.start.rotation.values(), self.target.rotation.values());
        let first = usize::from(!self.free_start);
        for &i in &self.turning {
            for (j, &t) in times.iter().enumerate().take(self.knots + 1).skip(first) {
                let delta = at[j].rotation.values()[i] - (ra[i] + (rb[i] - ra[i]) * t);
                out.push(match self.excursion {
                    Some(cap) => cap * (delta / cap).clamp(-1.0 + 1e-12, 1.0 - 1e-12).atanh(),
                    None => delta,
                });
            }
        }
        out
    }

    /// The deployment of point `x` (of length [`dimension`](Self::dimension)), with `steps`
    /// shapes of `samples` samples. Its last waypoint is the target, bit for bit.
    ///
    /// # Panics
    /// If `x` has the wrong length.
    pub fn deployment(&self, x: &[f64], steps: usize, samples: usize) -> Deployment {
        assert_eq!(x.len(), self.dimension(), "one value per variable");
        let times = self.times();
        let ext = self.extensions(x, &times);
        let rot = self.rotations(x, &times);
        let last = times.len() - 1;
        let waypoints = times
            .iter()
            .enumerate()
            .map(|(j, &t)| {
                let configuration = if j == last {
                    self.target.clone()
                } else {
                    let values = rot[j].clone();
                    Configuration {
                        extension: ext[j].clone(),
                        rotation: match self.target.rotation {
                            Rotation::Base(_) => Rotation::Base(values),
                            Rotation::Actuator(_) => Rotation::Actuator(values),
                        },
                    }
                };
                Waypoint { t, configuration }
            })
            .collect();
        Deployment {
            steps,
            samples,
            waypoints,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Tube;

    fn pair() -> Robot {
        let t = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
        Robot::new(vec![t.clone(), t]).unwrap()
    }

    #[test]
    fn zero_is_the_linear_insertion_and_the_target_is_exact() {
        let r = pair();
        let target = Configuration::with_base_rotation(vec![0.1, 0.07], vec![0.0, 2.5]);
        let start = Configuration::with_base_rotation(vec![0.0, 0.0], vec![0.0, 2.5]);
        let p = Parametrisation::new(&r, &start, &target, true, &OptimizeSettings::default());
        assert_eq!(p.dimension(), 2 * 4 + 2 * 4);
        let d = p.deployment(&vec![0.0; p.dimension()], 10, 20);
        assert_eq!(d.waypoints.len(), 5);
        assert_eq!(d.waypoints[4].configuration, target);
        for w in &d.waypoints {
            let c = &w.configuration;
            assert!((c.extension[0] - 0.1 * w.t).abs() < 1e-15);
            assert!((c.extension[1] - 0.07 * w.t).abs() < 1e-15);
            assert_eq!(c.rotation.values(), &[0.0, 2.5]);
        }
        d.validate(&r, "deployment.").unwrap();
    }

    #[test]
    fn lifting_to_nested_knots_keeps_the_deployment() {
        let r = pair();
        let target = Configuration::with_base_rotation(vec![0.1, 0.07], vec![0.0, 2.5]);
        let start = Configuration::with_base_rotation(vec![0.0, 0.0], vec![0.0, 2.5]);
        for (excursion, insertion_only) in [(None, true), (Some(0.8), true), (None, false)] {
            let settings = OptimizeSettings {
                knots: 1,
                max_rotation_excursion: excursion,
                insertion_only,
                ..OptimizeSettings::default()
            };
            let p1 = Parametrisation::new(&r, &start, &target, true, &settings);
            let p3 = p1.with_knots(3);
            let x1: Vec<f64> = (0..p1.dimension()).map(|v| 0.3 * v as f64 - 0.4).collect();
            let x3 = p3.lift(&p1, &x1);
            let (d1, d3) = (p1.deployment(&x1, 10, 20), p3.deployment(&x3, 10, 20));
            for k in 0..=40 {
                let t = k as f64 / 40.0;
                let (c1, c3) = (d1.configuration_at(t), d3.configuration_at(t));
                for i in 0..2 {
                    assert!((c1.extension[i] - c3.extension[i]).abs() < 1e-14);
                    let (u, v) = (c1.rotation.values()[i], c3.rotation.values()[i]);
                    assert!((u - v).abs() < 1e-9, "{u} vs {v}");
                }
            }
        }
    }

    #[test]
    fn constraints_hold_for_any_point() {
        let r = pair();
        let target = Configuration::with_base_rotation(vec![0.1, 0.07], vec![0.0, 2.5]);
        let start = Configuration::with_base_rotation(vec![0.0, 0.0], vec![0.0, 2.5]);
        let settings = OptimizeSettings {
            knots: 4,
            max_rotation_excursion: Some(0.3),
            fixed_rotation: vec![1],
            ..OptimizeSettings::default()
        };
        let p = Parametrisation::new(&r, &start, &target, true, &settings);
        assert_eq!(p.dimension(), 2 * 5 + 5);
        let mut state = 12345u64;
        for _ in 0..200 {
            let x: Vec<f64> = (0..p.dimension())
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 20.0
                })
                .collect();
            let d = p.deployment(&x, 10, 20);
            d.validate(&r, "deployment.").unwrap();
            assert_eq!(d.waypoints.last().unwrap().configuration, target);
            for w in d.waypoints.windows(2) {
                let (a, b) = (&w[0].configuration, &w[1].configuration);
                for i in 0..2 {
                    assert!(b.extension[i] >= a.extension[i]);
                    assert!((0.0..=target.extension[i]).contains(&b.extension[i]));
                }
            }
            for w in &d.waypoints {
                let c = w.configuration.rotation.values();
                assert_eq!(c[0], 0.0);
                assert!((c[1] - 2.5).abs() < 0.3);
            }
        }
    }
}
