//! Value types of scenario files that accept several spellings (a number for every joint or a
//! list per joint; `"model"` or numbers; a list of split values or a range; ...). Each has a
//! hand-written `Deserialize` so that a wrong value is reported at its own line and column with
//! a sentence that says what is accepted (serde's untagged enums only say "did not match any
//! variant").

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, de::value::MapAccessDeserializer};
use std::fmt;

/// A per-joint quantity: one number for every joint, or one per joint (in the model's joint
/// order). Every entry is finite.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum JointValues {
    /// The same value for every joint.
    All(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl JointValues {
    /// The values for `dof` joints; `what` names the field in the error.
    pub fn resolve(&self, what: &str, dof: usize) -> Result<Vec<f64>, String> {
        match self {
            JointValues::All(v) => Ok(vec![*v; dof]),
            JointValues::Each(v) if v.len() == dof => Ok(v.clone()),
            JointValues::Each(v) => Err(format!(
                "{what} has {} entries, the robot has {dof} joints",
                v.len()
            )),
        }
    }

    /// Every value, for range checks.
    pub fn values(&self) -> Vec<f64> {
        match self {
            JointValues::All(v) => vec![*v],
            JointValues::Each(v) => v.clone(),
        }
    }
}

fn finite<E: de::Error>(v: f64) -> Result<f64, E> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(E::custom(format!("{v} is not a finite number")))
    }
}

struct JointValuesVisitor;

impl<'de> Visitor<'de> for JointValuesVisitor {
    type Value = JointValues;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number (for every joint) or a list of numbers (one per joint)")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<JointValues, E> {
        Ok(JointValues::All(finite(v)?))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<JointValues, E> {
        Ok(JointValues::All(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<JointValues, E> {
        Ok(JointValues::All(v as f64))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<JointValues, A::Error> {
        let mut out = Vec::new();
        while let Some(Finite(v)) = seq.next_element::<Finite>()? {
            out.push(v);
        }
        Ok(JointValues::Each(out))
    }
}

/// One finite number of a list: checked as an element, so that an error points at the entry
/// (`limits.acceleration[2]`), not at the whole list.
struct Finite(f64);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        Ok(Finite(finite(v)?))
    }
}

impl<'de> Deserialize<'de> for JointValues {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(JointValuesVisitor)
    }
}

/// A joint limit (velocity, acceleration or torque): what the user wrote.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum LimitSpec {
    /// `"model"` (or `"urdf"`): the robot description's limits, times `scale`.
    FromModel {
        /// Factor applied to the model's limits (> 0).
        scale: f64,
    },
    /// `"none"`: no limit.
    None,
    /// Symmetric limits `|value| <= max` (a number or one per joint, > 0).
    Symmetric(JointValues),
    /// `{ lower = [...], upper = [...] }`: asymmetric limits.
    Bounds {
        /// Lower bounds.
        lower: JointValues,
        /// Upper bounds.
        upper: JointValues,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitTable {
    scale: Option<f64>,
    lower: Option<JointValues>,
    upper: Option<JointValues>,
}

fn positive<E: de::Error>(values: &[f64]) -> Result<(), E> {
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| **v <= 0.0) {
        let at = if values.len() > 1 {
            format!(" (entry {i})")
        } else {
            String::new()
        };
        return Err(E::custom(format!(
            "a limit must be positive, got {v}{at}; write {{ lower = [...], upper = [...] }} for bounds that are not symmetric about zero"
        )));
    }
    Ok(())
}

struct LimitVisitor;

impl<'de> Visitor<'de> for LimitVisitor {
    type Value = LimitSpec;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(
            "\"model\", \"none\", a number, a list of numbers, { scale = ... } or { lower = [...], upper = [...] }",
        )
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<LimitSpec, E> {
        match v {
            "model" | "urdf" => Ok(LimitSpec::FromModel { scale: 1.0 }),
            "none" => Ok(LimitSpec::None),
            other => Err(E::custom(format!(
                "unknown limit '{other}': expected \"model\" (the robot description's limits), \"none\", numbers, {{ scale = ... }} or {{ lower = [...], upper = [...] }}{}",
                crate::suggest::did_you_mean(other, &["model", "urdf", "none"])
            ))),
        }
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<LimitSpec, E> {
        let v = finite(v)?;
        positive(&[v])?;
        Ok(LimitSpec::Symmetric(JointValues::All(v)))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<LimitSpec, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<LimitSpec, E> {
        self.visit_f64(v as f64)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<LimitSpec, A::Error> {
        let v = JointValuesVisitor.visit_seq(seq)?;
        positive(&v.values())?;
        Ok(LimitSpec::Symmetric(v))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<LimitSpec, A::Error> {
        let t = LimitTable::deserialize(MapAccessDeserializer::new(map))?;
        match (t.scale, t.lower, t.upper) {
            (Some(s), None, None) => {
                if !(s.is_finite() && s > 0.0) {
                    return Err(de::Error::custom(format!(
                        "scale = {s}: the factor on the model's limits must be positive"
                    )));
                }
                Ok(LimitSpec::FromModel { scale: s })
            }
            (None, Some(lower), Some(upper)) => Ok(LimitSpec::Bounds { lower, upper }),
            _ => Err(de::Error::custom(
                "write either { scale = factor } (the model's limits scaled) or { lower = [...], upper = [...] }",
            )),
        }
    }
}

impl<'de> Deserialize<'de> for LimitSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(LimitVisitor)
    }
}

/// `torque_speed` of `[limits]`: the model's laws, constant limits, or a law for every joint.
#[derive(Clone, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum TorqueSpeedChoice {
    /// `"model"` (default): the laws of the robot description (model files can give one per
    /// joint; URDF has none, so constant).
    #[default]
    Model,
    /// `"constant"`: constant torque limits even where the model gives a law.
    Constant,
    /// A linear law for every joint (see [`LinearLawSpec`]).
    Linear(LinearLawSpec),
}

/// `{ kind = "linear", ... }`: the driving torque falls linearly from the stall torque (the
/// torque limit) at rest to zero at the no-load speed.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearLawSpec {
    /// Must be `"linear"` (or `"constant"`, which means the same as the string `"constant"`).
    pub kind: String,
    /// Joint speed at which the driving torque reaches zero (rad/s or m/s).
    pub no_load_speed: Option<JointValues>,
    /// Fraction of the stall torque left at the joint's velocity limit, in [0, 1): sets the
    /// no-load speed to `velocity_limit / (1 - fraction)`.
    pub fraction_at_velocity_limit: Option<JointValues>,
    /// `"symmetric"` (default), `"motor_line"` or `"stall"`: the limit on braking torque.
    pub braking: Option<tandem_model::BrakingQuadrant>,
}

struct TorqueSpeedVisitor;

impl<'de> Visitor<'de> for TorqueSpeedVisitor {
    type Value = TorqueSpeedChoice;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("\"model\", \"constant\" or { kind = \"linear\", ... }")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<TorqueSpeedChoice, E> {
        match v {
            "model" => Ok(TorqueSpeedChoice::Model),
            "constant" => Ok(TorqueSpeedChoice::Constant),
            other => Err(E::custom(format!(
                "unknown torque_speed '{other}': expected \"model\", \"constant\" or {{ kind = \"linear\", ... }}{}",
                crate::suggest::did_you_mean(other, &["model", "constant"])
            ))),
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<TorqueSpeedChoice, A::Error> {
        let law = LinearLawSpec::deserialize(MapAccessDeserializer::new(map))?;
        match law.kind.as_str() {
            "constant" => Ok(TorqueSpeedChoice::Constant),
            "linear" => {
                match (&law.no_load_speed, &law.fraction_at_velocity_limit) {
                    (Some(_), Some(_)) | (None, None) => {
                        return Err(de::Error::custom(
                            "a linear torque-speed law needs exactly one of no_load_speed and fraction_at_velocity_limit",
                        ));
                    }
                    (Some(w), None) => {
                        if let Some(v) = w.values().iter().find(|v| **v <= 0.0) {
                            return Err(de::Error::custom(format!(
                                "no_load_speed = {v}: must be positive"
                            )));
                        }
                    }
                    (None, Some(f)) => {
                        if let Some(v) = f.values().iter().find(|v| !(0.0..1.0).contains(*v)) {
                            return Err(de::Error::custom(format!(
                                "fraction_at_velocity_limit = {v}: must be in [0, 1)"
                            )));
                        }
                    }
                }
                Ok(TorqueSpeedChoice::Linear(law))
            }
            other => Err(de::Error::custom(format!(
                "unknown kind '{other}': expected \"linear\" or \"constant\"{}",
                crate::suggest::did_you_mean(other, &["linear", "constant"])
            ))),
        }
    }
}

impl<'de> Deserialize<'de> for TorqueSpeedChoice {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(TorqueSpeedVisitor)
    }
}

/// One table or a list of tables (`x = { ... }` or `[[x]]`).
#[derive(Clone, Debug, PartialEq)]
pub struct OneOrMany<T>(pub Vec<T>);

impl<T> Default for OneOrMany<T> {
    fn default() -> Self {
        Self(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table or a list of tables")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<T>()? {
                    out.push(v);
                }
                Ok(OneOrMany(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                Ok(OneOrMany(vec![T::deserialize(
                    MapAccessDeserializer::new(map),
                )?]))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

/// Fewest stages of a uniform grid: on a single stage a path that starts and ends at rest
/// has zero path speed at both ends, so it would take forever.
pub const MIN_STAGES: usize = 2;

/// Why a grid needs [`MIN_STAGES`] stages, for messages.
pub fn min_stages_reason() -> String {
    format!(
        "a grid needs at least {MIN_STAGES} stages (on one stage the path speed is zero at both ends of a path that starts and ends at rest: the motion would take forever)"
    )
}

/// `gridpoints` of `[planner]`: a number of stages or `"auto"`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum GridpointsSpec {
    /// N uniform stages (N + 1 gridpoints).
    Stages(usize),
    /// toppra-style automatic grid ([`crate::sections::AutoGridSpec`]).
    Auto,
}

impl<'de> Deserialize<'de> for GridpointsSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = GridpointsSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number of stages (>= 2) or \"auto\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<GridpointsSpec, E> {
                if v < MIN_STAGES as i64 {
                    return Err(E::custom(format!(
                        "gridpoints = {v}: {}",
                        min_stages_reason()
                    )));
                }
                Ok(GridpointsSpec::Stages(v as usize))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<GridpointsSpec, E> {
                self.visit_i64(v.min(i64::MAX as u64) as i64)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<GridpointsSpec, E> {
                if v == "auto" {
                    Ok(GridpointsSpec::Auto)
                } else {
                    Err(E::custom(format!(
                        "gridpoints = \"{v}\": expected a number of stages or \"auto\""
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// Values of a split fraction (`[split] a`, `b`): a list, one number, or
/// `{ from, to, step }` (at most 10001 values, rounded to 12 decimals so that 0.1 steps give 0.3,
/// not 0.30000000000000004).
#[derive(Clone, Debug, PartialEq)]
pub struct Values(pub Vec<f64>);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSpec {
    from: f64,
    to: f64,
    step: f64,
}

struct ValuesVisitor;

impl<'de> Visitor<'de> for ValuesVisitor {
    type Value = Values;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a list of numbers or { from = ..., to = ..., step = ... }")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Values, E> {
        Ok(Values(vec![v]))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Values, E> {
        Ok(Values(vec![v as f64]))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Values, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element::<f64>()? {
            out.push(v);
        }
        Ok(Values(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Values, A::Error> {
        let r = RangeSpec::deserialize(MapAccessDeserializer::new(map))?;
        if !(r.from.is_finite() && r.to.is_finite() && r.step.is_finite() && r.step > 0.0) {
            return Err(de::Error::custom(format!(
                "{{ from = {}, to = {}, step = {} }}: needs finite ends and a positive step",
                r.from, r.to, r.step
            )));
        }
        let n = ((r.to - r.from) / r.step + 1e-9).floor();
        if !(0.0..=10_000.0).contains(&n) {
            return Err(de::Error::custom(format!(
                "{{ from = {}, to = {}, step = {} }}: gives {} values (at most 10001, to >= from)",
                r.from,
                r.to,
                r.step,
                n + 1.0
            )));
        }
        let n = n as usize;
        Ok(Values(
            (0..=n)
                .map(|k| ((r.from + k as f64 * r.step) * 1e12).round() / 1e12)
                .collect(),
        ))
    }
}

impl<'de> Deserialize<'de> for Values {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ValuesVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct V {
        v: Values,
    }

    fn values(text: &str) -> Result<Vec<f64>, String> {
        toml::from_str::<V>(text)
            .map(|v| v.v.0)
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn split_values_from_lists_and_ranges() {
        let v = values("v = { from = 0.0, to = 1.0, step = 0.1 }").unwrap();
        assert_eq!(v.len(), 11);
        assert_eq!(v[3], 0.3);
        assert_eq!(v[10], 1.0);
        assert_eq!(values("v = [0.2, 0.5]").unwrap(), vec![0.2, 0.5]);
        assert_eq!(values("v = 0.5").unwrap(), vec![0.5]);
        assert!(values("v = { from = 0.0, to = 1.0, step = 0.0 }").is_err());
        assert!(values("v = { from = 1.0, to = 0.0, step = 0.1 }").is_err());
        let e = values("v = { from = 0.0, to = 1.0, stpe = 0.1 }").unwrap_err();
        assert!(e.contains("stpe"), "{e}");
    }
}
