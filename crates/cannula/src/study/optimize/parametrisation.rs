//! The deployment as a point of R^n: K interior knots at fixed times, every tube's extension
//! and rotation input at each, with the constraints built in.

use crate::model::Robot;
use crate::model::{Configuration, Rotation};
use crate::model::{Deployment, Waypoint};

use super::settings::OptimizeSettings;

/// Scale of the extension variables: a unit step changes an interval's weight by this much
/// (rotations are in radians), so that one step size suits both.
const EXTENSION_SCALE: f64 = 0.2;

/// Power q of the knot times t_j = 1 − (1 − j/(K + 1))^q: knots denser towards the end of the
/// deployment, where the robot is long and a change of its actuation moves most of its shape
/// (on the paper's pair, q = 2 gives E 9 % below uniform knots, q = 1/2 twice uniform's;
/// docs/optimize.md).
pub const KNOT_SPACING: f64 = 2.0;

/// Waypoints per unit time of the written schedule (besides the knots): the rotations follow
/// a cubic through the knots, sampled this densely.
pub const SCHEDULE_POINTS: usize = 40;

/// Scale of the common mode of the rotation variables (all tubes turned alike) when every
/// tube turns: a common rotation turns the whole robot about the base axis, which moves the
/// shape already deployed, so the search starts with a quarter of the step along it.
const COMMON_MODE: f64 = 0.25;

/// How a point x ∈ R^n of the search becomes a deployment from `start` (t = 0) to `target`
/// (t = 1, exactly) through K interior knots at t_j = 1 − (1 − j/(K + 1))^q
/// ([`KNOT_SPACING`] q = 2: denser towards the end).
///
/// - **Extensions**, insertion only (the default): tube i moves from a_i to b_i in K + 1
///   intervals with weights w_ij = max(0, 1 + 0.2·x_ij)·(t_{j+1} − t_j), e_i(t_j) = a_i +
///   (b_i − a_i)·W_ij with W_ij the cumulative share of the weights (W_ij = t_j, the linear
///   insertion, if all are 0), linear between knots. So extensions are monotone and within
///   [a_i, b_i] ⊂ [0, length] by construction, and a tube can stop or wait exactly (a weight
///   of 0). Without `insertion_only`: e_i(t_j) = clamp(a_i + (b_i − a_i)·t_j + ℓ_i·x_ij, 0,
///   length_i), ℓ_i = max(|b_i − a_i|, 1 mm).
/// - **Rotations**: the input of tube i is the straight line from start to target plus an
///   offset δ_i(t) = C(z_i)(t), the cubic Hermite interpolant C of knot offsets z_ij (slopes
///   the mean of the adjacent chords' slopes; z = 0 at t = 1, and at t = 0 unless the start is
///   free), or δ_i(t) = X·tanh(C(z_i)(t)/X) with `max_rotation_excursion` X, so |δ| < X at
///   every t. When every tube turns (two or more), z_ij = y_ij − (1 − c)·ȳ_j with ȳ_j the
///   mean over the tubes and c = 1/4, so that the common mode (a rotation of the whole robot)
///   moves a quarter as far per unit step; otherwise z = y. Tubes in `fixed_rotation` stay on
///   the line.
/// - **Waypoints**: the knots and [`SCHEDULE_POINTS`] evenly spaced times, the rotations
///   sampled from the cubic there (between waypoints the deployment is linear, as the input
///   format says).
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
    /// Whether the common mode of the rotations is scaled (every tube turns, two or more).
    common_mode: bool,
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
        let turning: Vec<usize> = (0..n)
            .filter(|i| !settings.fixed_rotation.contains(&(i + 1)))
            .collect();
        Parametrisation {
            start: start.clone(),
            target: target.clone(),
            knots: settings.knots,
            moving,
            common_mode: n >= 2 && turning.len() == n,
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

    /// Knot times t_0 = 0, t_j = 1 − (1 − j/(K + 1))^q ([`KNOT_SPACING`] q), t_{K+1} = 1.
    pub fn times(&self) -> Vec<f64> {
        let k = self.knots;
        (0..=k + 1)
            .map(|j| match j {
                0 => 0.0,
                j if j == k + 1 => 1.0,
                j => 1.0 - (1.0 - j as f64 / (k + 1) as f64).powf(KNOT_SPACING),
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
                    .zip(times.windows(2))
                    .map(|(z, t)| (1.0 + EXTENSION_SCALE * z).max(0.0) * (t[1] - t[0]))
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

    /// Raw rotation offsets z at every knot, [j][i] (0 for fixed tubes, at t = 1, and at
    /// t = 0 unless the start is free), from the rotation variables.
    fn offsets(&self, x: &[f64], times: &[f64]) -> Vec<Vec<f64>> {
        let n = self.lengths.len();
        let last = times.len() - 1;
        let mut z = vec![vec![0.0; n]; times.len()];
        let per = self.per_rotation();
        let first = usize::from(!self.free_start);
        let offset = self.extension_variables();
        for (v, &i) in self.turning.iter().enumerate() {
            let xs = &x[offset + v * per..offset + (v + 1) * per];
            for (y, row) in xs.iter().zip(&mut z[first..last]) {
                row[i] = *y;
            }
        }
        if self.common_mode {
            for row in &mut z[first..last] {
                let mean = row.iter().sum::<f64>() / n as f64;
                row.iter_mut()
                    .for_each(|v| *v -= (1.0 - COMMON_MODE) * mean);
            }
        }
        z
    }

    /// The offset δ of tube i at time t from the knot offsets z (cubic Hermite, capped).
    fn offset_at(&self, z: &[Vec<f64>], times: &[f64], i: usize, t: f64) -> f64 {
        let raw = hermite(times, |j| z[j][i], t);
        match self.excursion {
            Some(cap) => cap * (raw / cap).tanh(),
            None => raw,
        }
    }

    /// The same parametrisation with `knots` interior knots.
    pub fn with_knots(&self, knots: usize) -> Self {
        Parametrisation {
            knots,
            ..self.clone()
        }
    }

    /// The joint values of the deployment of x at time t (the start at t = 0 but for free
    /// rotations, the target exactly at t = 1).
    fn configuration_at(
        &self,
        ext: &[Vec<f64>],
        z: &[Vec<f64>],
        times: &[f64],
        t: f64,
    ) -> Configuration {
        if t >= 1.0 {
            return self.target.clone();
        }
        let last = times.len() - 1;
        let j = times.partition_point(|&u| u <= t).clamp(1, last);
        let f = (t - times[j - 1]) / (times[j] - times[j - 1]);
        let extension = if t <= 0.0 {
            self.start.extension.clone()
        } else {
            ext[j - 1]
                .iter()
                .zip(&ext[j])
                .map(|(p, q)| if f >= 1.0 { *q } else { p + f * (q - p) })
                .collect()
        };
        let (a, b) = (self.start.rotation.values(), self.target.rotation.values());
        let values = (0..a.len())
            .map(|i| {
                let line = if t <= 0.0 {
                    a[i]
                } else {
                    a[i] + (b[i] - a[i]) * t
                };
                if self.turning.contains(&i) {
                    line + self.offset_at(z, times, i, t)
                } else {
                    line
                }
            })
            .collect();
        Configuration {
            extension,
            rotation: match self.target.rotation {
                Rotation::Base(_) => Rotation::Base(values),
                Rotation::Actuator(_) => Rotation::Actuator(values),
            },
        }
    }

    /// The point of this parametrisation whose deployment has, at this one's knots, the joint
    /// values of `coarse`'s deployment of `x` there: the same extensions at every time when
    /// the coarse knots are among these (K = 2K' + 1), and rotations through the coarse
    /// cubic's values at the knots.
    pub fn lift(&self, coarse: &Parametrisation, x: &[f64]) -> Vec<f64> {
        let ct = coarse.times();
        let (cext, cz) = (coarse.extensions(x, &ct), coarse.offsets(x, &ct));
        let times = self.times();
        let at: Vec<_> = times
            .iter()
            .map(|&t| coarse.configuration_at(&cext, &cz, &ct, t))
            .collect();
        let (a, b) = (&self.start.extension, &self.target.extension);
        let mut out = Vec::with_capacity(self.dimension());
        for &i in &self.moving {
            let share = |j: usize| (at[j].extension[i] - a[i]) / (b[i] - a[i]);
            if self.insertion_only {
                for j in 0..=self.knots {
                    let w = (share(j + 1) - share(j)) / (times[j + 1] - times[j]);
                    out.push((w - 1.0) / EXTENSION_SCALE);
                }
            } else {
                let scale = (b[i] - a[i]).abs().max(1e-3);
                for (j, &t) in times.iter().enumerate().take(self.knots + 1).skip(1) {
                    out.push((at[j].extension[i] - (a[i] + (b[i] - a[i]) * t)) / scale);
                }
            }
        }
        // Raw offsets z at the knots, then the variables y (inverting the common mode).
        let (ra, rb) = (self.start.rotation.values(), self.target.rotation.values());
        let first = usize::from(!self.free_start);
        let n = self.lengths.len();
        let mut z = vec![vec![0.0; n]; times.len()];
        for &i in &self.turning {
            for (j, &t) in times.iter().enumerate().take(self.knots + 1).skip(first) {
                let line = if j == 0 {
                    ra[i]
                } else {
                    ra[i] + (rb[i] - ra[i]) * t
                };
                let delta = at[j].rotation.values()[i] - line;
                z[j][i] = match self.excursion {
                    Some(cap) => cap * (delta / cap).clamp(-1.0 + 1e-12, 1.0 - 1e-12).atanh(),
                    None => delta,
                };
            }
        }
        if self.common_mode {
            for row in &mut z[first..=self.knots] {
                let mean = row.iter().sum::<f64>() / n as f64;
                let lift = (1.0 - COMMON_MODE) / COMMON_MODE * mean;
                row.iter_mut().for_each(|v| *v += lift);
            }
        }
        for &i in &self.turning {
            out.extend((first..=self.knots).map(|j| z[j][i]));
        }
        out
    }

    /// The deployment of point `x` (of length [`dimension`](Self::dimension)), with `steps`
    /// shapes of `samples` samples: waypoints at the knots and at [`SCHEDULE_POINTS`] evenly
    /// spaced times. Its last waypoint is the target, bit for bit.
    ///
    /// # Panics
    /// If `x` has the wrong length.
    pub fn deployment(&self, x: &[f64], steps: usize, samples: usize) -> Deployment {
        assert_eq!(x.len(), self.dimension(), "one value per variable");
        let times = self.times();
        let ext = self.extensions(x, &times);
        let z = self.offsets(x, &times);
        let mut at: Vec<f64> = (0..=SCHEDULE_POINTS)
            .map(|k| k as f64 / SCHEDULE_POINTS as f64)
            .chain(times.iter().copied())
            .collect();
        at.sort_by(f64::total_cmp);
        at.dedup_by(|u, v| (*u - *v).abs() < 1e-9);
        let waypoints = at
            .iter()
            .map(|&t| Waypoint {
                t,
                configuration: self.configuration_at(&ext, &z, &times, t),
            })
            .collect();
        Deployment {
            steps,
            samples,
            waypoints,
        }
    }
}

/// The cubic Hermite interpolant at t of values v(j) at the increasing times `times`, slopes
/// the mean of the adjacent chords' slopes (one chord at the ends): C¹, exact for straight
/// lines, and local (a knot moves the curve over its two neighbouring intervals only).
fn hermite(times: &[f64], v: impl Fn(usize) -> f64, t: f64) -> f64 {
    let n = times.len();
    let chord = |j: usize| (v(j + 1) - v(j)) / (times[j + 1] - times[j]);
    let slope = |j: usize| match j {
        0 => chord(0),
        j if j == n - 1 => chord(n - 2),
        j => 0.5 * (chord(j - 1) + chord(j)),
    };
    let j = times.partition_point(|&u| u <= t).clamp(1, n - 1) - 1;
    let h = times[j + 1] - times[j];
    let u = ((t - times[j]) / h).clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    (2.0 * u3 - 3.0 * u2 + 1.0) * v(j)
        + (u3 - 2.0 * u2 + u) * h * slope(j)
        + (3.0 * u2 - 2.0 * u3) * v(j + 1)
        + (u3 - u2) * h * slope(j + 1)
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
        // The knots (0, 7/16, 3/4, 15/16, 1) and 41 evenly spaced times, 3/4 among them.
        assert_eq!(p.times(), vec![0.0, 0.4375, 0.75, 0.9375, 1.0]);
        assert_eq!(d.waypoints.len(), 41 + 2);
        for t in p.times() {
            assert!(d.waypoints.iter().any(|w| w.t == t), "knot {t}");
        }
        assert_eq!(d.waypoints[0].t, 0.0);
        assert_eq!(d.waypoints.last().unwrap().configuration, target);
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
            // The same extensions at every time (the coarse knots are among the fine ones).
            for k in 0..=160 {
                let t = k as f64 / 160.0;
                let (c1, c3) = (d1.configuration_at(t), d3.configuration_at(t));
                for i in 0..2 {
                    assert!((c1.extension[i] - c3.extension[i]).abs() < 1e-14);
                }
            }
            // The rotations through the coarse schedule's values at the fine knots.
            let t1 = p1.times();
            let (e1, z1) = (p1.extensions(&x1, &t1), p1.offsets(&x1, &t1));
            for t in p3.times() {
                let c1 = p1.configuration_at(&e1, &z1, &t1, t);
                let c3 = d3.configuration_at(t);
                for i in 0..2 {
                    let (u, v) = (c1.rotation.values()[i], c3.rotation.values()[i]);
                    assert!((u - v).abs() < 1e-9, "{u} vs {v} at t = {t}");
                }
            }
        }
    }

    #[test]
    fn the_cubic_interpolates_is_c1_and_keeps_straight_lines() {
        let t = [0.0, 0.4375, 0.75, 0.9375, 1.0];
        let v = [0.3, -0.2, 0.5, 0.1, 0.0];
        for (j, &tj) in t.iter().enumerate() {
            assert!((hermite(&t, |i| v[i], tj) - v[j]).abs() < 1e-15);
        }
        // Straight lines are kept; the slope is continuous across the knots.
        for k in 0..=100 {
            let u = k as f64 / 100.0;
            let line = hermite(&t, |i| 2.0 * t[i] - 1.0, u);
            assert!((line - (2.0 * u - 1.0)).abs() < 1e-14);
        }
        let h = 1e-6;
        for &tj in &t[1..4] {
            let f = |u: f64| hermite(&t, |i| v[i], u);
            let (left, right) = ((f(tj) - f(tj - h)) / h, (f(tj + h) - f(tj)) / h);
            assert!(
                (left - right).abs() < 1e-4 * (1.0 + left.abs()),
                "{left} vs {right}"
            );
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
