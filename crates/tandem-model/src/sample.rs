//! Seeded random models and states, for tests and benchmarks of every crate (like Pinocchio's
//! sample models). Nothing here is tuned to any fixture robot.

use crate::Real;
use crate::chain::{
    ActuatorSpec, ChainSpec, InertiaSpec, JointSpec, JointType, LimitsSpec, LinkSpec, OriginSpec,
};

/// A small, fast, seedable pseudo-random generator (SplitMix64). Deterministic across platforms.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> Real {
        (self.next_u64() >> 11) as Real / (1u64 << 53) as Real
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * self.unit()
    }

    /// A vector of `n` values uniform in [lo, hi).
    pub fn vector(&mut self, n: usize, lo: Real, hi: Real) -> Vec<Real> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }

    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.unit() * n as Real) as usize % n.max(1)
    }

    /// A random unit vector.
    pub fn unit_vector(&mut self) -> [Real; 3] {
        loop {
            let v = [
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            ];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                return [v[0] / n, v[1] / n, v[2] / n];
            }
        }
    }
}

/// Options of [`random_chain`].
#[derive(Clone, Copy, Debug)]
pub struct RandomChainOptions {
    /// Number of movable joints.
    pub dof: usize,
    /// Probability that a movable joint is prismatic.
    pub prismatic_probability: Real,
    /// Probability of an extra fixed link after each joint.
    pub fixed_link_probability: Real,
    /// Probability that a joint hangs from a random earlier link instead of the previous one
    /// (makes a branched tree).
    pub branch_probability: Real,
    /// Whether joints get rotor inertia and gear ratios.
    pub actuators: bool,
}

impl Default for RandomChainOptions {
    fn default() -> Self {
        Self {
            dof: 6,
            prismatic_probability: 0.2,
            fixed_link_probability: 0.3,
            branch_probability: 0.0,
            actuators: true,
        }
    }
}

/// A random physically valid model description: random axes, origins, masses, centres of mass
/// and full inertia tensors at random orientations (built from random principal moments that
/// satisfy the triangle inequality).
pub fn random_chain(seed: u64, opts: &RandomChainOptions) -> ChainSpec {
    let mut rng = SplitMix64::new(seed);
    let mut joints = Vec::new();
    let mut links: Vec<String> = vec!["base".into()];
    let mut last = "base".to_string();
    let mut k = 0;
    for i in 0..opts.dof {
        let parent = if i > 0 && rng.unit() < opts.branch_probability {
            links[rng.below(links.len())].clone()
        } else {
            last.clone()
        };
        let kind = if rng.unit() < opts.prismatic_probability {
            JointType::Prismatic
        } else {
            JointType::Revolute
        };
        let link = format!("link{i}");
        let actuator = if opts.actuators {
            ActuatorSpec {
                gear_ratio: Some(rng.uniform(1.0, 100.0)),
                rotor_inertia: Some(rng.uniform(0.0, 1e-4)),
                ..ActuatorSpec::default()
            }
        } else {
            ActuatorSpec::default()
        };
        joints.push(JointSpec {
            name: format!("joint{i}"),
            kind,
            axis: rng.unit_vector(),
            origin: Some(random_origin(&mut rng)),
            parent: Some(parent),
            limits: LimitsSpec {
                velocity: Some(rng.uniform(1.0, 3.0)),
                acceleration: Some(rng.uniform(2.0, 10.0)),
                effort: Some(rng.uniform(10.0, 100.0)),
                ..LimitsSpec::default()
            },
            actuator,
            link: random_link(&mut rng, &link),
        });
        links.push(link.clone());
        last = link.clone();
        if rng.unit() < opts.fixed_link_probability {
            let fixed = format!("fixed{k}");
            k += 1;
            joints.push(JointSpec {
                name: format!("fixed_joint{k}"),
                kind: JointType::Fixed,
                axis: [0.0, 0.0, 1.0],
                origin: Some(random_origin(&mut rng)),
                parent: Some(link),
                limits: LimitsSpec::default(),
                actuator: ActuatorSpec::default(),
                link: random_link(&mut rng, &fixed),
            });
            links.push(fixed.clone());
            last = fixed;
        }
    }
    ChainSpec {
        name: format!("random{seed}"),
        gravity: crate::model::DEFAULT_GRAVITY,
        base: "base".into(),
        joints,
        frames: Vec::new(),
    }
}

fn random_origin(rng: &mut SplitMix64) -> OriginSpec {
    OriginSpec {
        xyz: [
            rng.uniform(-0.4, 0.4),
            rng.uniform(-0.4, 0.4),
            rng.uniform(-0.4, 0.4),
        ],
        rpy: [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        ],
    }
}

fn random_link(rng: &mut SplitMix64, name: &str) -> LinkSpec {
    // Principal moments from a random box: always satisfy the triangle inequality.
    let m = rng.uniform(0.2, 5.0);
    let (x, y, z) = (
        rng.uniform(0.02, 0.5),
        rng.uniform(0.02, 0.5),
        rng.uniform(0.02, 0.5),
    );
    let p = [
        m * (y * y + z * z) / 12.0,
        m * (x * x + z * z) / 12.0,
        m * (x * x + y * y) / 12.0,
    ];
    let r = crate::spatial::rpy_to_matrix([
        rng.uniform(-3.0, 3.0),
        rng.uniform(-1.5, 1.5),
        rng.uniform(-3.0, 3.0),
    ]);
    let i = r * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(p)) * r.transpose();
    LinkSpec {
        name: name.into(),
        length: None,
        mass: m,
        com: Some([
            rng.uniform(-0.2, 0.2),
            rng.uniform(-0.2, 0.2),
            rng.uniform(-0.2, 0.2),
        ]),
        inertia: Some(InertiaSpec::Tensor {
            ixx: i[(0, 0)],
            iyy: i[(1, 1)],
            izz: i[(2, 2)],
            ixy: i[(0, 1)],
            ixz: i[(0, 2)],
            iyz: i[(1, 2)],
        }),
    }
}
