//! `[robot]` (a [`DeviceSpec`]) -> a `tandem-model` [`Model`]: the file, its placement, gravity
//! and drive-train overrides.

use crate::error::Result;
use crate::sections::DeviceSpec;
use crate::source::SourceFile;
use crate::values::JointValues;
use nalgebra::Vector3;
use tandem_model::{
    Actuator, Joint, Model, ModelBuilder, Parent, Transform, model_from_toml_file,
    model_from_urdf_file,
};
use toml::Spanned;

/// Loads the device's model (URDF or Tandem model file, relative to the scenario) and applies
/// the actuator overrides. Place it with [`place_device`] after any further [`rebuild_model`].
pub fn read_device(source: &SourceFile, device: &Spanned<DeviceSpec>) -> Result<Model> {
    let d = device.get_ref();
    let mut model = match (&d.urdf, &d.model) {
        (Some(u), None) => {
            let file = source.resolve(u.get_ref());
            if !file.exists() {
                return Err(
                    source.error_at(u, format!("robot.urdf: no such file '{}'", file.display()))
                );
            }
            model_from_urdf_file(&file)
                .map_err(|e| source.error_at(u, format!("robot.urdf '{}': {e}", file.display())))?
        }
        (None, Some(m)) => {
            let file = source.resolve(m.get_ref());
            if !file.exists() {
                return Err(
                    source.error_at(m, format!("robot.model: no such file '{}'", file.display()))
                );
            }
            model_from_toml_file(&file)
                .map_err(|e| source.error_at(m, format!("robot.model '{}': {e}", file.display())))?
        }
        (Some(_), Some(_)) => {
            return Err(source.error_at(device, "[robot]: give either urdf or model, not both"));
        }
        (None, None) => {
            return Err(source.error_at(
                device,
                "[robot]: needs urdf = \"file.urdf\" or model = \"file.toml\" (relative to the scenario file)",
            ));
        }
    };
    if let Some(over) = &d.actuators {
        let o = over.get_ref();
        let n = model.dof();
        let get = |what: &str, v: &Option<JointValues>, min_exclusive: bool| {
            v.as_ref()
                .map(|v| {
                    let vals = v
                        .resolve(&format!("robot.actuators.{what}"), n)
                        .map_err(|m| source.error_at(over, m))?;
                    if let Some((j, x)) = vals
                        .iter()
                        .enumerate()
                        .find(|(_, x)| if min_exclusive { **x <= 0.0 } else { **x < 0.0 })
                    {
                        return Err(source.error_at(
                            over,
                            format!(
                                "robot.actuators.{what}[{j}] ({}) = {x}: must be {}",
                                model.joint(j).name,
                                if min_exclusive { "positive" } else { ">= 0" }
                            ),
                        ));
                    }
                    Ok(vals)
                })
                .transpose()
        };
        let gear = get("gear_ratio", &o.gear_ratio, true)?;
        let rotor = get("rotor_inertia", &o.rotor_inertia, false)?;
        let viscous = get("viscous_friction", &o.viscous_friction, false)?;
        let coulomb = get("coulomb_friction", &o.coulomb_friction, false)?;
        model = rebuild_model(&model, |j, joint| {
            let a = &mut joint.actuator;
            if let Some(g) = &gear {
                a.gear_ratio = g[j];
            }
            if let Some(r) = &rotor {
                a.rotor_inertia = r[j];
            }
            if let Some(v) = &viscous {
                a.viscous_friction = v[j];
            }
            if let Some(c) = &coulomb {
                a.coulomb_friction = c[j];
            }
        })
        .map_err(|e| source.error_at(over, format!("robot.actuators: {e}")))?;
    }
    Ok(model)
}

/// Places the device's model: base pose and gravity of the `[robot]` section.
pub fn place_device(
    source: &SourceFile,
    device: &Spanned<DeviceSpec>,
    mut model: Model,
) -> Result<Model> {
    let d = device.get_ref();
    if let Some(base) = &d.base {
        if !base.xyz.iter().chain(&base.rpy).all(|v| v.is_finite()) {
            return Err(source.error_at(device, "robot.base: xyz and rpy must be finite"));
        }
        model = model.with_base_pose(&Transform::from_xyz_rpy(base.xyz, base.rpy));
    }
    if let Some(g) = d.gravity {
        if !g.iter().all(|v| v.is_finite()) {
            return Err(source.error_at(device, "robot.gravity must be finite"));
        }
        model = model.with_gravity(Vector3::from(g));
    }
    Ok(model)
}

/// The same model with `edit` applied to every joint (limits, actuator), rebuilt through
/// [`ModelBuilder`] so that the model's validation and derived data (reflected rotor inertia)
/// stay right. Call before placing the base (the world frame is rebuilt at the origin).
pub fn rebuild_model(
    model: &Model,
    mut edit: impl FnMut(usize, &mut Joint),
) -> tandem_model::Result<Model> {
    let world = model
        .frames()
        .first()
        .map(|f| f.name.clone())
        .unwrap_or_else(|| "world".into());
    let mut b = ModelBuilder::new(model.name(), &world);
    b.gravity(model.gravity());
    for (i, body) in model.bodies().iter().enumerate() {
        let mut joint = body.joint.clone();
        edit(i, &mut joint);
        let parent = body.parent.map_or(Parent::World, Parent::Body);
        b.add_joint(parent, joint, &body.name, body.inertia)?;
    }
    for f in model.frames().iter().skip(1) {
        let is_body_frame = f.body.is_some_and(|i| model.bodies()[i].name == f.name);
        if is_body_frame {
            continue;
        }
        b.add_frame(
            &f.name,
            f.body.map_or(Parent::World, Parent::Body),
            f.placement,
        )?;
    }
    b.build()
}

/// Sets the torque-speed law of every joint.
pub fn with_actuators(model: &Model, actuators: &[Actuator]) -> tandem_model::Result<Model> {
    rebuild_model(model, |j, joint| joint.actuator = actuators[j])
}
