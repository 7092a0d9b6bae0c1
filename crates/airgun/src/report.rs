//! The shot as the JSON object `airgun shot --json` prints and the Python
//! package returns: the [`Shot`]'s fields with the names of gun, pellet,
//! spring model and integrator.

use crate::fire::ShotSettings;
use crate::setup::Setup;
use crate::shot::Shot;
use airgun_model::{Model, SpringModel};

/// The spring model as reports name it: `massless`, `mass-corrected` or
/// `finite elements (n = N)`.
pub fn spring_name(m: &Model) -> String {
    match m.options().spring_model {
        SpringModel::Massless => "massless".into(),
        SpringModel::MassCorrected => "mass-corrected".into(),
        SpringModel::FiniteElement(n) => format!("finite elements (n = {n})"),
    }
}

/// The shot as a JSON object: every serialised field of [`Shot`] (SI
/// units), and `gun`, `pellet`, `barrel_length` (m), `spring_model`,
/// `elements` (spring nodes) and `integrator`.
pub fn shot_json(
    setup: &Setup,
    model: &Model,
    settings: &ShotSettings,
    shot: &Shot,
) -> serde_json::Result<serde_json::Value> {
    let (gun, pellet) = setup.names();
    let mut v = serde_json::to_value(shot)?;
    let obj = v.as_object_mut().expect("a shot serialises to an object");
    obj.insert("gun".into(), gun.into());
    obj.insert("pellet".into(), pellet.into());
    obj.insert("barrel_length".into(), model.gun().barrel.length.into());
    obj.insert("spring_model".into(), spring_name(model).into());
    obj.insert("elements".into(), model.nodes().into());
    obj.insert("integrator".into(), settings.integrator.describe().into());
    Ok(v)
}
