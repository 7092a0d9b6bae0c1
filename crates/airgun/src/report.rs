//! The shot as the JSON object `airgun shot --json` prints and the Python
//! package returns: the [`Shot`]'s fields with the names of gun, pellet,
//! spring model and integrator.

use crate::fire::ShotSettings;
use crate::setup::Setup;
use crate::shot::Shot;
use airgun_model::{Model, SpringModel, SpringStress};

/// The spring model as reports name it: `massless`, `mass-corrected` or
/// `finite elements (n = N)`.
pub fn spring_name(m: &Model) -> String {
    let g = m.gun();
    if !g.spring.is_coil() {
        return "none (gas ram)".into();
    }
    let ram = if g.gas_ram.is_some() {
        " and a gas ram"
    } else {
        ""
    };
    let coil = match m.options().spring_model {
        SpringModel::Massless => "massless".to_string(),
        SpringModel::MassCorrected => "mass-corrected".to_string(),
        SpringModel::FiniteElement(n) => format!("finite elements (n = {n})"),
    };
    coil + ram
}

/// The wire spring's shear stress at full cock (precompression plus
/// stroke; [`airgun_model::Spring::stress_at`]), `None` for a catalogue
/// spring.
pub fn spring_stress(m: &Model) -> Option<SpringStress> {
    let g = m.gun();
    g.spring
        .stress_at(g.spring.precompression + g.chamber.stroke)
}

/// The shot as a JSON object: every serialised field of [`Shot`] (SI
/// units), and `gun`, `pellet`, `barrel_length` (m), `spring_model`,
/// `elements` (spring nodes), `integrator` and `spring_stress` (Pa, of a
/// wire spring at full cock, or null).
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
    obj.insert(
        "spring_stress".into(),
        match spring_stress(model) {
            Some(st) => serde_json::json!({
                "stress": st.stress,
                "wahl_factor": st.wahl_factor,
                "index": st.index,
                "force": st.force,
                "tensile_strength": st.tensile_strength,
                "limit": st.limit,
                "limit_set_removed": st.limit_set_removed,
                "takes_a_set": st.stress > st.limit,
            }),
            None => serde_json::Value::Null,
        },
    );
    Ok(v)
}
