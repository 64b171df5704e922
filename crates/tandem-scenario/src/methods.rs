//! Planner names. Each kind of system reads its own ([`ArmMethod`], [`CoopPlanner`],
//! [`TablePlanner`]), from the file (`planner.method`) or the command line (`--method`); a name
//! of another kind's planner is an error that says which kind it plans and lists this kind's.

use serde::{Deserialize, Deserializer, de};
use std::str::FromStr;
use tandem_coop::CoopMethod;
use tandem_topp::Method;

/// The planners of single-arm scenarios, for messages.
pub const SINGLE_ARM_METHODS: &str =
    "ra (reachability), ni (phase-plane integration) or dp (dynamic programming)";
/// The planners of cooperating arms (tandem-coop).
pub const COOP_METHODS: &[&str] = &["lpp-ni", "lpp-ra", "old", "old-ni"];
/// The planners of robot-and-table scenarios (tandem-table).
pub const TABLE_METHODS: &[&str] = &["dp"];

/// Why planner `name` does not apply to a system that is planned with `supported` (`system`
/// says which, e.g. "cooperating arms carrying an object"): names the kind of system the
/// planner belongs to, or suggests the nearest supported name.
pub fn method_mismatch(name: &str, system: &str, supported: &[&str]) -> String {
    let owner = if ["ra", "ni", "dp"].contains(&name) {
        Some("a single arm")
    } else if COOP_METHODS.contains(&name) {
        Some("cooperating arms carrying an object")
    } else {
        None
    };
    let list = supported.join(", ");
    match owner {
        Some(o) => format!(
            "planner '{name}' plans {o}; this scenario describes {system}, planned with {list}"
        ),
        None => format!(
            "unknown planner '{name}': this scenario describes {system}, planned with {list}{}",
            crate::suggest::did_you_mean(name, supported)
        ),
    }
}

/// A planner of a single arm (tandem-topp's RA, NI or DP).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ArmMethod(pub Method);

impl FromStr for ArmMethod {
    type Err = String;
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "ra" => Ok(ArmMethod(Method::Ra)),
            "ni" => Ok(ArmMethod(Method::Ni)),
            "dp" => Ok(ArmMethod(Method::Dp)),
            other if COOP_METHODS.contains(&other) => Err(format!(
                "planner '{other}' plans cooperating arms carrying an object; a single arm is planned with {SINGLE_ARM_METHODS}"
            )),
            other => Err(format!(
                "unknown planner '{other}': expected {SINGLE_ARM_METHODS}{}",
                crate::suggest::did_you_mean(other, &["ra", "ni", "dp"])
            )),
        }
    }
}

/// A planner of cooperating arms (tandem-coop's LPP and OLD).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoopPlanner(pub CoopMethod);

impl FromStr for CoopPlanner {
    type Err = String;
    fn from_str(name: &str) -> Result<Self, String> {
        let method = match name {
            "lpp-ni" => CoopMethod::LppNi,
            "lpp-ra" => CoopMethod::LppRa,
            "old" => CoopMethod::Old,
            "old-ni" => CoopMethod::OldNi,
            other => {
                return Err(method_mismatch(
                    other,
                    "cooperating arms carrying an object",
                    COOP_METHODS,
                ));
            }
        };
        Ok(CoopPlanner(method))
    }
}

/// The planner of a robot and a table: the DP over each split (tandem-table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TablePlanner;

impl FromStr for TablePlanner {
    type Err = String;
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "dp" => Ok(TablePlanner),
            other => Err(method_mismatch(
                other,
                "a robot with a positioning table",
                TABLE_METHODS,
            )),
        }
    }
}

/// Each planner name reads from a string with its `FromStr`, whose error is the message.
macro_rules! deserialize_from_str {
    ($($t:ty),*) => {$(
        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                String::deserialize(d)?.parse().map_err(de::Error::custom)
            }
        }
    )*};
}

deserialize_from_str!(ArmMethod, CoopPlanner, TablePlanner);
