//! Issue 15: guns from the robustness campaign (`validation/CAMPAIGN.md`,
//! seed 15) that used to fail mid-shot, and the input checks that replaced
//! failures with refusals.

mod common;

use airgun::solve::{LinearSolverKind, Method};
use airgun::{fire, Integrator, Outcome, Setup, ShotSettings};
use approx::assert_relative_eq;
use common::setup_with;

/// Campaign gun 0 (40 elements): 28 mm port in a 35 mm chamber. The native
/// NDF at 1e-2 halved its step to underflow: a failed factorisation (a
/// Jacobian evaluated at a rejected full-Newton iterate, with non-finite
/// entries) was reused for every smaller step.
const GUN_0: &str = "chamber.diameter_mm=35.157753902544755 chamber.stroke_mm=110.368557642334 chamber.seal_cavity_depth_mm=0.6322153198082716 chamber.port_diameter_mm=28.158138186770657 chamber.port_length_mm=6.700298393301156 chamber.heat_transfer_w_m2k=124.53606286116137 piston.mass_kg=0.4734875906827099 piston.seal_friction_kgf=4.110263900450056 spring.precompression_mm=8.558318124778957 spring.free_length_mm=309.01739224312325 spring.rate_n_per_m=7345.045282082335 spring.mass_kg=0.9665552706902326 barrel.bore_mm=5.5 barrel.length_m=0.3597298240516942 barrel.breech_gap_mm=0.8459285420474291 pellet.mass_g=0.24837466155037743 pellet.moment_of_inertia_kg_m2=0.0000000007513333511898918 pellet.breaking_force_kgf=4.934664295004713 pellet.elastic_friction_kgf=0.24284508788069004 pellet.skirt_depth_mm=0.6180145534473348 pellet.skirt_friction=0.2556643488553533 spring.total_coils=none spring.outside_diameter_mm=none spring.wire_diameter_mm=none spring.shear_modulus_gpa=none spring.density_kg_m3=none barrel.twist_m_per_turn=none model.elements=40";

/// Campaign gun 10 (40 elements): diffsol's BDF at 1e-2 stopped with "too
/// many nonlinear solver failures within one step".
const GUN_10: &str = "chamber.diameter_mm=27.205715337583687 chamber.stroke_mm=69.83585102108935 chamber.seal_cavity_depth_mm=0 chamber.port_diameter_mm=26.61871107001105 chamber.port_length_mm=22.073099951455436 chamber.heat_transfer_w_m2k=124.98326667947907 piston.mass_kg=0.6821218822385401 piston.seal_friction_kgf=1.2164819642494167 spring.precompression_mm=22.28133919761464 spring.free_length_mm=186.27696377478955 spring.rate_n_per_m=6023.592458315099 spring.mass_kg=2.7724504996555868 barrel.bore_mm=6.35 barrel.length_m=0.14803161763487124 barrel.breech_gap_mm=0.3621881788032153 pellet.mass_g=0.2159384740800388 pellet.moment_of_inertia_kg_m2=0.0000000008707179121092363 pellet.breaking_force_kgf=0.5289371460391048 pellet.elastic_friction_kgf=0.10422122031803627 pellet.skirt_depth_mm=0.057859038199903456 pellet.skirt_friction=0.07582171773897779 spring.total_coils=none spring.outside_diameter_mm=none spring.wire_diameter_mm=none spring.shear_modulus_gpa=none spring.density_kg_m3=none barrel.twist_m_per_turn=none model.elements=40";

/// Campaign gun 28 (at 40 elements; 31 mm port in a 36 mm chamber, the flow
/// always near equal pressures): undamped full Newton two-cycled on the
/// port law's square root, 49,402 steps and 76,690 Newton failures at 1e-3
/// (3.4 s) for a shot of about a thousand steps.
const GUN_28: &str = "chamber.diameter_mm=35.61932200324054 chamber.stroke_mm=58.854052156733715 chamber.seal_cavity_depth_mm=0.3452994453222188 chamber.port_diameter_mm=30.918866716211234 chamber.port_length_mm=0 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.2039075898933661 piston.seal_friction_kgf=0.8530321182015804 spring.precompression_mm=51.07048049174547 spring.free_length_mm=223.87346567758613 spring.rate_n_per_m=2933.7691335369686 spring.mass_kg=0.16934087127682484 barrel.bore_mm=6.35 barrel.length_m=0.5790552321886011 barrel.breech_gap_mm=0.13594151714035638 pellet.mass_g=4.25445786270558 pellet.moment_of_inertia_kg_m2=0.000000017155037716894576 pellet.breaking_force_kgf=4.469926801779569 pellet.elastic_friction_kgf=0.035228376452031585 pellet.skirt_depth_mm=0.028885121336579167 pellet.skirt_friction=0.2799456143465705 spring.total_coils=none spring.outside_diameter_mm=none spring.wire_diameter_mm=none spring.shear_modulus_gpa=none spring.density_kg_m3=none barrel.twist_m_per_turn=0.267856316653329 model.elements=40";

/// Campaign gun 17 (400 elements): no seal cavity, no channel, a 1.24 mm
/// port: no integrator finished it at any tolerance (chamber gas mass
/// negative as the piston arrived).
const GUN_17: &str = "chamber.diameter_mm=22.59044958327526 chamber.stroke_mm=30.328873717228287 chamber.seal_cavity_depth_mm=0 chamber.port_diameter_mm=1.2370094594715448 chamber.port_length_mm=0 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.09224732140655863 piston.seal_friction_kgf=1.9188805539913867 spring.precompression_mm=47.72039570244657 spring.free_length_mm=216.58631940558664 spring.rate_n_per_m=6807.998775831644 spring.mass_kg=0.15085746954238366 barrel.bore_mm=5.5 barrel.length_m=0.5578436991540922 barrel.breech_gap_mm=0.9083913000353298 pellet.mass_g=0.3480005040435923 pellet.moment_of_inertia_kg_m2=0.0000000010527015247318667 pellet.breaking_force_kgf=0.09121591205753907 pellet.elastic_friction_kgf=0.9042368490385623 pellet.skirt_depth_mm=0.8555097805915071 pellet.skirt_friction=0.040920751893284424 spring.total_coils=none spring.outside_diameter_mm=none spring.wire_diameter_mm=none spring.shear_modulus_gpa=none spring.density_kg_m3=none barrel.twist_m_per_turn=none model.elements=400";

/// Campaign gun 269 (40 elements): at 1e-2 the native NDF ended in "100
/// events in a row ... the events chatter", piston bounces 2e-11 s apart
/// with the piston at the wall and the spring ringing: each long implicit
/// step after a release drove the piston back into the wall at once.
const GUN_269: &str = "chamber.diameter_mm=15.117344330201972 chamber.stroke_mm=61.17082476673447 chamber.seal_cavity_depth_mm=0.3621474141886434 chamber.port_diameter_mm=9.027456429123118 chamber.port_length_mm=37.7358843411117 chamber.heat_transfer_w_m2k=403.28877787708484 piston.mass_kg=0.12005626423748204 piston.seal_friction_kgf=3.1696248360313413 spring.precompression_mm=53.84647909085493 spring.total_coils=30 spring.wire_diameter_mm=1.9081457203159178 spring.outside_diameter_mm=9.39518364941104 spring.free_length_mm=184.97063992380572 barrel.bore_mm=5.5 barrel.length_m=0.35568925119866635 barrel.breech_gap_mm=0.7725214622283584 pellet.mass_g=0.4439075344646295 pellet.moment_of_inertia_kg_m2=0.000000001342820291755504 pellet.breaking_force_kgf=1.3554052869881401 pellet.elastic_friction_kgf=0.5008902669402004 pellet.skirt_depth_mm=1.2756082546721244 pellet.skirt_friction=0.13704617052285126 barrel.twist_m_per_turn=none model.elements=40";

/// Campaign gun 127 (40 elements): at 1e-5 the native NDF drove the piston,
/// just released from the wall, 16 mm through the chamber end (the reversal
/// root started at exactly zero and was never seen to cross), then stopped
/// on a negative chamber gas mass.
const GUN_127: &str = "chamber.diameter_mm=16.003714508901414 chamber.stroke_mm=110.3102012328696 chamber.seal_cavity_depth_mm=0.45090269899042734 chamber.port_diameter_mm=13.097847245000779 chamber.port_length_mm=23.80739235743302 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.09536137065151684 piston.seal_friction_kgf=2.784857359790326 spring.precompression_mm=68.3316181796717 spring.free_length_mm=368.627625411321 spring.rate_n_per_m=16826.46966203629 spring.mass_kg=0.27738329377107124 barrel.bore_mm=5.5 barrel.length_m=0.41740613248139935 barrel.breech_gap_mm=1.242363627136628 pellet.mass_g=3.5709680047868813 pellet.moment_of_inertia_kg_m2=0.000000010802178214480315 pellet.breaking_force_kgf=1.1842598477422124 pellet.elastic_friction_kgf=0.6025937898500462 pellet.skirt_depth_mm=1.9369479750391947 pellet.skirt_friction=0.025647064182882196 spring.total_coils=none spring.outside_diameter_mm=none spring.wire_diameter_mm=none spring.shear_modulus_gpa=none spring.density_kg_m3=none barrel.twist_m_per_turn=0.7904286242145422 model.elements=40";

/// Campaign gun 3292 of `just campaign-fast` (40 elements): at 1e-2 the
/// native NDF located a piston reversal inside a step whose interpolated
/// state had a breech gas mass of -2e-12 kg, and the run stopped there.
const GUN_3292: &str = "chamber.diameter_mm=34.701154123932994 chamber.stroke_mm=112.5198775815782 chamber.seal_cavity_depth_mm=0.99464686226636 chamber.port_diameter_mm=2.1196487042954626 chamber.port_length_mm=33.43736852210628 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.182385376060673 piston.seal_friction_kgf=3.201426942728649 spring.precompression_mm=18.291691858165233 spring.total_coils=50 spring.wire_diameter_mm=1.948919863559235 spring.outside_diameter_mm=14.80697951840352 spring.free_length_mm=261.3922309604442 barrel.bore_mm=6.35 barrel.length_m=0.2326485176716305 barrel.breech_gap_mm=0.7959065887536403 pellet.mass_g=0.26215426910758277 pellet.moment_of_inertia_kg_m2=0.0000000010570715516090506 pellet.breaking_force_kgf=1.7082941751867813 pellet.elastic_friction_kgf=0.9206604659169683 pellet.skirt_depth_mm=2.8285666364621393 pellet.skirt_friction=0.13682672894237388 barrel.twist_m_per_turn=none model.elements=40";

/// Campaign gun 124 of `just campaign-fast` (40 elements): at 1e-2 diffsol's
/// BDF reported a piston-velocity sign change from below (no event) in the
/// step where the released piston also crossed the chamber's end, and the
/// crossing was lost with it: the piston went 8 mm through the end.
const GUN_124: &str = "chamber.diameter_mm=17.095440405946867 chamber.stroke_mm=96.72701524225407 chamber.seal_cavity_depth_mm=0.4211640771175025 chamber.port_diameter_mm=12.914161998753903 chamber.port_length_mm=13.587846381041452 chamber.heat_transfer_w_m2k=190.5919298935977 piston.mass_kg=0.45339369513580746 piston.seal_friction_kgf=3.1935464883847686 spring.precompression_mm=61.35727894853523 spring.total_coils=46 spring.wire_diameter_mm=3.3166829264953885 spring.outside_diameter_mm=16.164350542790487 spring.free_length_mm=343.9917381627418 barrel.bore_mm=4.5 barrel.length_m=0.5927581437456209 barrel.breech_gap_mm=0.27988091796052506 pellet.mass_g=0.18303167260132108 pellet.moment_of_inertia_kg_m2=0.0000000003706391370176753 pellet.breaking_force_kgf=4.10467407461225 pellet.elastic_friction_kgf=0.2381022791144618 pellet.skirt_depth_mm=1.5661536745450224 pellet.skirt_friction=0.2401904909900688 barrel.twist_m_per_turn=0.7746545426147204 model.elements=40";

/// Campaign gun 162 of `just campaign-fast` (40 elements): at 1e-2 diffsol's
/// BDF released the piston from the wall with the forward velocity it had
/// drifted to there, in the backward mode, so neither its reversal nor its
/// wall root could fire; and the chamber, nearly emptied, kept taking steps
/// to a mass of -1e-9 kg (its tolerance: 1e-7 kg) down to step underflow.
const GUN_162: &str = "chamber.diameter_mm=17.019829560996627 chamber.stroke_mm=41.18493057416407 chamber.seal_cavity_depth_mm=0.8929650350097053 chamber.port_diameter_mm=4.306925069194436 chamber.port_length_mm=0 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.5929337555513537 piston.seal_friction_kgf=0.9575630835373489 spring.precompression_mm=13.910440289644237 spring.total_coils=28 spring.wire_diameter_mm=2.026187363594894 spring.outside_diameter_mm=13.36841079883024 spring.free_length_mm=161.38858737840155 barrel.bore_mm=6.35 barrel.length_m=0.5802601403253651 barrel.breech_gap_mm=0.570623519903914 pellet.mass_g=0.4573054681611851 pellet.moment_of_inertia_kg_m2=0.0000000018439699739929388 pellet.breaking_force_kgf=0.2906713113010577 pellet.elastic_friction_kgf=0.06486141063870687 pellet.skirt_depth_mm=2.612749553201037 pellet.skirt_friction=0.2649974555791857 barrel.twist_m_per_turn=0.6058836502778898 model.elements=40";

/// Campaign gun 1 (40 elements): at 1e-5 diffsol's ESDIRK34 panicked in
/// its root finder (`InterpolationTimeOutsideCurrentStep`) with the piston
/// creeping back at 5e-5 m/s; the panic was caught and the shot failed.
const GUN_1: &str = "chamber.diameter_mm=22.94192136200189 chamber.stroke_mm=32.13742205819017 chamber.seal_cavity_depth_mm=0.7409934230669704 chamber.port_diameter_mm=17.863633413936032 chamber.port_length_mm=13.691206374035545 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.08247590450757131 piston.seal_friction_kgf=3.6708485100125223 spring.precompression_mm=15.19465834147767 spring.total_coils=26 spring.wire_diameter_mm=2.8890096745116223 spring.outside_diameter_mm=18.584793099334558 spring.free_length_mm=148.12153059112163 barrel.bore_mm=6.35 barrel.length_m=0.2831313571730868 barrel.breech_gap_mm=1.4871113144921029 pellet.mass_g=0.2813250474297299 pellet.moment_of_inertia_kg_m2=0.0000000011343729224985283 pellet.breaking_force_kgf=4.703991679447895 pellet.elastic_friction_kgf=0.278871871622821 pellet.skirt_depth_mm=2.0431003732380275 pellet.skirt_friction=0.17392607477299077 barrel.twist_m_per_turn=none model.elements=40";

/// Campaign gun 1276 of `just campaign-fast` (40 elements, no seal cavity):
/// at 1e-2 diffsol's BDF released the piston forward from sticking a hair
/// past the chamber's end, where the wall root starts below zero: it ran
/// 0.7 mm through the end and the chamber's gas mass went negative.
const GUN_1276: &str = "chamber.diameter_mm=18.5473346757097 chamber.stroke_mm=36.00291937291017 chamber.seal_cavity_depth_mm=0 chamber.port_diameter_mm=6.11539450623238 chamber.port_length_mm=6.810497358197538 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.0684038208640294 piston.seal_friction_kgf=0.2574805587910439 spring.precompression_mm=71.02242148618599 spring.total_coils=23 spring.wire_diameter_mm=1.9368731702278292 spring.outside_diameter_mm=10.692318140557749 spring.free_length_mm=179.1177834001674 barrel.bore_mm=4.5 barrel.length_m=0.5048602568262122 barrel.breech_gap_mm=1.2371616938363856 pellet.mass_g=1.8834443766670412 pellet.moment_of_inertia_kg_m2=0.00000000381397486275076 pellet.breaking_force_kgf=4.083866477001588 pellet.elastic_friction_kgf=0.6041252028409226 pellet.skirt_depth_mm=0.9633831576961559 pellet.skirt_friction=0.054585900075475 barrel.twist_m_per_turn=0.6302989508790864 model.elements=40";

/// Campaign gun 3300 of `just campaign-fast` (40 elements): at 1e-3 the
/// native BDF took the breech (7e-9 m^3 behind a port of 20.8 mm in a
/// 21.6 mm chamber) from 2.6e-8 to 2.4e-11 kg of gas in 5 accepted steps,
/// against the sign of its derivative, its weighted errors up to 8 hidden
/// in the RMS norm over 94 components; at 2e14 K Newton then failed to a
/// step-size underflow.
const GUN_3300: &str = "chamber.diameter_mm=21.611074436213553 chamber.stroke_mm=118.52085676649918 chamber.seal_cavity_depth_mm=0.10157334558698705 chamber.port_diameter_mm=20.810420378016783 chamber.port_length_mm=19.547558072763135 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.08986862734415997 piston.seal_friction_kgf=1.4165766756828218 spring.precompression_mm=76.27095439234353 spring.free_length_mm=309.385512874204 spring.rate_n_per_m=1625.9729327812063 spring.mass_kg=0.3854409260876485 barrel.bore_mm=4.5 barrel.length_m=0.3887700224121651 barrel.breech_gap_mm=0.2000870445136841 pellet.mass_g=0.35804941192583667 pellet.moment_of_inertia_kg_m2=0.0000000007250500591498196 pellet.breaking_force_kgf=4.290167334433149 pellet.elastic_friction_kgf=0.40756856601841907 pellet.skirt_depth_mm=0.7361083997686015 pellet.skirt_friction=0.20374757113954595 spring.total_coils=none spring.outside_diameter_mm=none spring.wire_diameter_mm=none spring.shear_modulus_gpa=none spring.density_kg_m3=none barrel.twist_m_per_turn=0.6080724305974068 model.elements=40";

/// Campaign gun 421 of `just campaign-fast` (400 elements, no seal cavity):
/// at 1e-3 the native NDF failed in the same way.
const GUN_421: &str = "chamber.diameter_mm=37.777137884073476 chamber.stroke_mm=60.8841326300731 chamber.seal_cavity_depth_mm=0 chamber.port_diameter_mm=25.41677276608881 chamber.port_length_mm=37.69428999035103 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.3197614547369757 piston.seal_friction_kgf=3.665016829131884 spring.precompression_mm=18.58471980719043 spring.total_coils=53 spring.wire_diameter_mm=3.0509895023132767 spring.outside_diameter_mm=22.26589356291209 spring.free_length_mm=279.19702355434737 barrel.bore_mm=6.35 barrel.length_m=0.12183642001951181 barrel.breech_gap_mm=0.5160564841424325 pellet.mass_g=0.153908858274421 pellet.moment_of_inertia_kg_m2=0.0000000006205989937770342 pellet.breaking_force_kgf=1.732250118858203 pellet.elastic_friction_kgf=0.37165747224206214 pellet.skirt_depth_mm=1.006427194584512 pellet.skirt_friction=0.24245586274464692 barrel.twist_m_per_turn=0.9148120510230322 model.elements=400";

/// Campaign gun 648 of `just campaign-fast` (400 elements, no seal cavity, a
/// port of nearly the chamber's bore): at 1e-5 the native BDF's component
/// bound, as first written, cut the step from 1e-6 s to 7e-9 s at the port
/// law's kink, where the breech energy's error did not fall with h, until
/// the 10^6-step limit.
const GUN_648: &str = "chamber.diameter_mm=16.84382801299883 chamber.stroke_mm=28.534341666782893 chamber.seal_cavity_depth_mm=0 chamber.port_diameter_mm=16.45694273607164 chamber.port_length_mm=5.568545954457487 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.18007463976337437 piston.seal_friction_kgf=1.6262374421340668 spring.precompression_mm=71.51667848555458 spring.total_coils=22 spring.wire_diameter_mm=1.918801627848512 spring.outside_diameter_mm=12.632331563289323 spring.free_length_mm=170.62155022654377 barrel.bore_mm=5.5 barrel.length_m=0.140377304501367 barrel.breech_gap_mm=0.7318151988494829 pellet.mass_g=2.1831873301574536 pellet.moment_of_inertia_kg_m2=0.000000006604141673726296 pellet.breaking_force_kgf=3.968559363333281 pellet.elastic_friction_kgf=0.6882063830868888 pellet.skirt_depth_mm=0.07034022740587964 pellet.skirt_friction=0.23998193593603206 barrel.twist_m_per_turn=0.3166380604070124 model.elements=400";

/// Campaign gun 222 (slow campaign, 40 elements): a 0.011 mm seal cavity
/// and no channel, so with the piston at the wall the chamber holds about
/// 1e-3 of its gas's scale.
const GUN_222: &str = "chamber.diameter_mm=15.674168378857908 chamber.stroke_mm=78.29062622938105 chamber.seal_cavity_depth_mm=0.011298968859170477 chamber.port_diameter_mm=9.427772114407487 chamber.port_length_mm=0 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.537002100693728 piston.seal_friction_kgf=1.8178074707343854 spring.precompression_mm=64.26110155570004 spring.total_coils=51 spring.wire_diameter_mm=3.172902376002016 spring.outside_diameter_mm=14.147422615801108 spring.free_length_mm=361.6359311316157 barrel.bore_mm=5.5 barrel.length_m=0.5098175237210731 barrel.breech_gap_mm=0.1611445125163675 pellet.mass_g=0.44261575880920345 pellet.moment_of_inertia_kg_m2=0.0000000013389126703978404 pellet.breaking_force_kgf=4.30243626949916 pellet.elastic_friction_kgf=0.661459029831209 pellet.skirt_depth_mm=0.10365967372519014 pellet.skirt_friction=0.26870261823417885 barrel.twist_m_per_turn=0.3937976359492071 model.elements=40";

/// The port law's regularisation width pinned at its default, for the
/// regressions found with it (a loose tolerance otherwise widens it).
const PINNED: &str = "model.flow_regularisation=1e-6";

fn setup(sets: &str, extra: &[&str]) -> Setup {
    let mut all: Vec<&str> = sets.split(' ').collect();
    all.extend_from_slice(extra);
    setup_with(&all)
}

fn shoot(s: &Setup, integrator: Integrator) -> airgun::Result<airgun::Shot> {
    let settings = ShotSettings {
        integrator,
        ..ShotSettings::default()
    };
    fire(&s.model()?, &settings)
}

/// `gun` fired with `integrator` and, as the independent reference, with the
/// NDF at 1e-9.
fn against_reference(gun: &str, integrator: Integrator) -> (airgun::Shot, airgun::Shot) {
    against_reference_with(gun, &[], integrator)
}

/// [`against_reference`] with `extra` settings.
fn against_reference_with(
    gun: &str,
    extra: &[&str],
    integrator: Integrator,
) -> (airgun::Shot, airgun::Shot) {
    let s = setup(gun, extra);
    let shot = shoot(&s, integrator).expect("fires");
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    (shot, tight)
}

/// `shot` (fired at rtol = atol = `tol`) took fewer than `max_steps` steps
/// and its muzzle velocity is within 10 x `tol` of `tight`'s.
fn assert_cheap_and_within_tolerance(
    shot: &airgun::Shot,
    tight: &airgun::Shot,
    tol: f64,
    max_steps: u64,
    name: &str,
) {
    assert!(
        shot.stats.steps < max_steps,
        "{name} at {tol:e}: {} steps",
        shot.stats.steps
    );
    assert_relative_eq!(
        shot.muzzle_velocity,
        tight.muzzle_velocity,
        max_relative = 10.0 * tol
    );
}

/// The piston ends no further than the chamber's end, `stroke` m (to 1e-6
/// relative).
fn assert_within_stroke(shot: &airgun::Shot, stroke: f64) {
    assert!(
        shot.piston_travel <= stroke * 1.000001,
        "{}",
        shot.piston_travel
    );
}

/// The gun is marginal: its peak breech pressure (2.17 MPa) is 1.5% above
/// what starts the pellet, so at 1e-2 the outcome may flip (with the error
/// test's component bound the pellet does not start; without it, it did).
/// What must hold at 1e-2 is a loose answer, not an error: the peak breech
/// pressure within 10 x rtol of the tight one; at 1e-3 the muzzle velocity
/// too.
#[test]
fn loose_ndf_renews_a_jacobian_that_failed_to_factorise() {
    let s = setup(GUN_0, &[]);
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    assert_eq!(tight.outcome, Outcome::MuzzleExit);
    for tol in [1e-2, 1e-3] {
        let loose = shoot(&s, Integrator::ndf(tol)).expect("fires");
        assert_relative_eq!(
            loose.peaks.breech_pressure.value,
            tight.peaks.breech_pressure.value,
            max_relative = 10.0 * tol
        );
        if tol < 1e-2 {
            assert_eq!(loose.outcome, Outcome::MuzzleExit);
            assert_relative_eq!(
                loose.muzzle_velocity,
                tight.muzzle_velocity,
                max_relative = 10.0 * tol
            );
        }
    }
}

/// Campaign gun 0 with the one-step implicit schemes: the partitioned one
/// took 2,139,134 steps (21 s) at 1e-3 and reached the campaign's step limit,
/// its Newton starting each stage from the derivative at the step's start
/// (the stiff gas components' residual times their eigenvalue); now under a
/// thousand at every loose tolerance (measured 745 / 754 / 297 at 1e-2 /
/// 1e-3 / 1e-4; the modal scheme 5,832 / 1,588 at 1e-2 / 1e-3).
#[test]
fn one_step_schemes_stay_cheap_on_a_wide_port_at_loose_tolerances() {
    let s = setup(GUN_0, &[]);
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    for tol in [1e-2, 1e-3, 1e-4] {
        let schemes = [
            ("partitioned", Integrator::partitioned(tol)),
            (
                "modal",
                Integrator::Modal {
                    rtol: tol,
                    atol: tol,
                },
            ),
        ];
        for (name, integrator) in schemes {
            let shot = shoot(&s, integrator).expect("fires");
            assert_eq!(shot.outcome, Outcome::MuzzleExit, "{name} at {tol:e}");
            assert_cheap_and_within_tolerance(&shot, &tight, tol, 20_000, name);
        }
    }
}

#[test]
fn diffsol_bdf_restarts_after_its_own_newton_gives_up() {
    let s = setup(GUN_10, &[]);
    let shot = shoot(&s, Integrator::bdf(1e-2)).expect("fires at 1e-2");
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    assert_eq!(shot.outcome, tight.outcome);
    assert_relative_eq!(
        shot.muzzle_velocity,
        tight.muzzle_velocity,
        max_relative = 0.1
    );
}

#[test]
fn damped_full_newton_keeps_a_wide_port_cheap_at_loose_tolerance() {
    let s = setup(GUN_28, &[]);
    for tol in [1e-2, 1e-3, 1e-4] {
        let shot = shoot(&s, Integrator::ndf(tol)).expect("fires");
        let st = &shot.stats;
        assert!(
            st.steps < 3_000 && st.newton_failures < 500,
            "rtol {tol:e}: {} steps, {} Newton failures",
            st.steps,
            st.newton_failures
        );
    }
}

#[test]
fn a_chamber_without_clearance_is_refused_with_the_depth_that_works() {
    let s = setup(GUN_17, &[]);
    let err = s.model().expect_err("no clearance").to_string();
    assert!(err.contains("end of the stroke"), "{err}");
    let depth = err
        .split("chamber.seal_cavity_depth_mm >= ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .expect("the message names a depth");
    let depth: f64 = depth.parse().expect("a number");
    // The named depth is accepted, and is 1e-4 of the stroke (30.33 mm).
    let at = format!("chamber.seal_cavity_depth_mm={depth}");
    let fixed = setup(GUN_17, &[&at]);
    assert_relative_eq!(depth, 1e-4 * 30.328873717228287, max_relative = 0.05);
    let shot = shoot(&fixed, Integrator::ndf(1e-7)).expect("fires");
    assert!(shot.energy.closure.abs() < 1e-5 * shot.energy.start_total);
    // Just below it, refused.
    let below = format!("chamber.seal_cavity_depth_mm={}", 0.9 * depth);
    assert!(setup(GUN_17, &[&below]).model().is_err());
}

#[test]
fn absurd_magnitudes_are_refused_with_the_plausible_range() {
    let mut s = Setup::benchmark();
    let err = s
        .set("piston.mass_kg=1e300")
        .and_then(|_| s.model().map(|_| ()));
    let msg = err.expect_err("refused").to_string();
    assert!(msg.contains("piston.mass_kg = 1e300"), "{msg}");
    assert!(msg.contains("plausible range 0.001 to 100"), "{msg}");
    // The RS2 and every bundled preset stay inside.
    for (gun, _) in airgun::GUN_PRESETS {
        for (pellet, _) in airgun::PELLET_PRESETS {
            let s = Setup::load(gun, pellet).expect("presets are plausible");
            s.model().expect("presets are valid");
        }
    }
}

#[test]
fn a_missing_file_states_the_os_error_once() {
    let err = Setup::load("/nonexistent/gun.toml", "jsb-0.670").expect_err("missing");
    // The message states it, and it is not also the error's source (which
    // an error-chain printer such as anyhow's `{:#}` would print again).
    let msg = err.to_string();
    assert_eq!(msg.matches("os error").count(), 1, "{msg}");
    assert!(std::error::Error::source(&err).is_none());
}

/// Issue 15's first report: at rtol = atol 1e-3 (and 1e-2) the benchmark
/// failed with every implicit integrator. Every adaptive method of the
/// catalogue now fires it, within 10 % of the tight answer (the accuracy
/// against the tolerance is the campaign's table, not asserted here).
#[test]
fn every_adaptive_integrator_fires_the_benchmark_at_loose_tolerances() {
    use airgun::integrator::{Options, CATALOGUE};
    let s = Setup::benchmark();
    let tight = shoot(&s, Integrator::ndf(1e-10))
        .expect("reference")
        .muzzle_velocity;
    for entry in CATALOGUE.iter().filter(|e| e.name != "euler") {
        for tol in [1e-2, 1e-3] {
            let shot = shoot(&s, (entry.build)(&Options::at(tol)))
                .unwrap_or_else(|e| panic!("{} at {tol:e}: {e}", entry.name));
            assert_eq!(shot.outcome, Outcome::MuzzleExit, "{}", entry.name);
            assert_relative_eq!(shot.muzzle_velocity, tight, max_relative = 0.1);
        }
    }
}

#[test]
fn close_events_shorten_the_next_step_instead_of_chattering() {
    let s = setup(GUN_269, &[]);
    let loose = shoot(&s, Integrator::ndf(1e-2)).expect("fires at 1e-2");
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    assert_eq!(loose.outcome, tight.outcome);
    assert_relative_eq!(loose.pellet_travel, tight.pellet_travel, max_relative = 0.1);
}

#[test]
fn a_piston_released_from_the_wall_cannot_pass_through_it() {
    let s = setup(GUN_127, &[]);
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    for tol in [1e-3, 1e-5] {
        let shot = shoot(&s, Integrator::ndf(tol)).expect("fires");
        assert_eq!(shot.outcome, tight.outcome);
        assert_within_stroke(&shot, 0.110310201232869);
        assert_relative_eq!(
            shot.muzzle_velocity,
            tight.muzzle_velocity,
            max_relative = 10.0 * tol
        );
    }
}

/// The gun's trouble is at the narrow port law's kink: the width is pinned
/// at the default (the width 1e-3 that rtol 1e-2 gives takes another path).
#[test]
fn a_refused_state_at_a_located_root_retakes_the_step_shorter() {
    let (loose, tight) = against_reference_with(GUN_3292, &[PINNED], Integrator::ndf(1e-2));
    assert_eq!(loose.outcome, tight.outcome);
    assert_relative_eq!(loose.piston_travel, tight.piston_travel, max_relative = 0.1);
}

#[test]
fn diffsol_sees_a_crossing_behind_a_root_it_reports_from_below() {
    let (loose, tight) = against_reference(GUN_124, Integrator::bdf(1e-2));
    assert_eq!(loose.outcome, Outcome::MuzzleExit);
    assert_within_stroke(&loose, 0.09672701524225407);
    assert_relative_eq!(
        loose.muzzle_velocity,
        tight.muzzle_velocity,
        max_relative = 0.05
    );
}

/// The width pinned at the default, as in the shot that needed the
/// projection (with the width 1e-3 of rtol 1e-2 it needs none).
#[test]
fn a_released_piston_starts_from_rest_and_an_emptied_chamber_keeps_a_trace() {
    let (loose, tight) = against_reference_with(GUN_162, &[PINNED], Integrator::bdf(1e-2));
    assert_eq!(loose.outcome, tight.outcome);
    assert!(
        loose.stats.projections > 0,
        "the projection is what this gun needs"
    );
    assert_relative_eq!(loose.pellet_travel, tight.pellet_travel, max_relative = 0.1);
}

/// The projection of a nearly empty gas volume keeps the gas totals exactly
/// and refuses anything beyond the tolerance.
#[test]
fn a_gas_volume_within_its_tolerance_of_empty_is_projected_with_the_totals_kept() {
    let model = setup_with(&[]).model().expect("the benchmark");
    let l = model.layout();
    let mode = model.initial_mode(&model.initial_state());
    let atol: Vec<f64> = model.scales().iter().map(|s| 1e-2 * s).collect();
    let mut y = model.initial_state();
    // The breech: half its mass tolerance below zero, its energy with it.
    y[l.m_b()] = -0.5 * atol[l.m_b()];
    y[l.e_b()] = -0.5 * atol[l.e_b()];
    let before = y.clone();
    assert!(model.check_state(&mode, 0.0, &y).is_err());
    assert!(model.project_into_domain(&mode, 0.0, &mut y, &atol));
    assert!(model.check_state(&mode, 0.0, &y).is_ok());
    let total = |y: &[f64], a: usize, b: usize| y[a] + y[b];
    assert_relative_eq!(
        total(&y, l.m_c(), l.m_b()),
        total(&before, l.m_c(), l.m_b()),
        max_relative = 1e-15
    );
    assert_relative_eq!(
        total(&y, l.u_c(), l.e_b()),
        total(&before, l.u_c(), l.e_b()),
        max_relative = 1e-15
    );
    assert_relative_eq!(y[l.m_b()], airgun_model::TRACE_OF_TOLERANCE * atol[l.m_b()]);
    // The trace has the chamber's specific energy (its temperature).
    assert_relative_eq!(
        y[l.e_b()] / y[l.m_b()],
        before[l.u_c()] / before[l.m_c()],
        max_relative = 1e-6
    );
    // Twice the tolerance below zero is a real refusal: nothing changes.
    let mut far = model.initial_state();
    far[l.m_b()] = -2.0 * atol[l.m_b()];
    let untouched = far.clone();
    assert!(!model.project_into_domain(&mode, 0.0, &mut far, &atol));
    assert_eq!(far, untouched);
}

#[test]
fn a_panic_inside_diffsol_is_a_step_retried_smaller() {
    let esdirk = Integrator::adaptive(Method::Esdirk34, LinearSolverKind::Bordered, 1e-5, 1e-5);
    let (shot, tight) = against_reference(GUN_1, esdirk);
    assert_eq!(shot.outcome, tight.outcome);
    assert_relative_eq!(shot.piston_travel, tight.piston_travel, max_relative = 1e-3);
}

#[test]
fn a_piston_released_forward_at_the_end_stays_against_it() {
    let (loose, tight) = against_reference(GUN_1276, Integrator::bdf(1e-2));
    assert_eq!(loose.outcome, Outcome::MuzzleExit);
    assert_within_stroke(&loose, 0.03600291937291017);
    // 10 x rtol is the campaign's criterion for the median, not for one
    // gun: this one lands at 1.1e-1 (28.08 against 25.43 m/s).
    assert_relative_eq!(
        loose.muzzle_velocity,
        tight.muzzle_velocity,
        max_relative = 0.15
    );
}

/// Gun 3300 and gun 421 fire at 1e-3 with the component bound of the error
/// test (`NdfSettings::component_bound`): the outcome is the reference's and
/// the piston's travel close to it. (At gun 421's 400 elements the breech's
/// peak temperature is still 4e4 K against the reference's 421 K: the
/// breech holds 1e-3 of its gas mass tolerance at that tolerance.)
#[test]
fn one_component_cannot_hide_its_error_among_the_springs() {
    let (loose, tight) = against_reference(
        GUN_3300,
        Integrator::native(airgun::solve::Formula::Bdf, 1e-3, 1e-3),
    );
    assert_eq!(loose.outcome, tight.outcome);
    assert_relative_eq!(loose.piston_travel, tight.piston_travel, max_relative = 0.1);
    assert_relative_eq!(
        loose.peaks.breech_temperature.value,
        tight.peaks.breech_temperature.value,
        max_relative = 0.5
    );
    let (loose, tight) = against_reference(GUN_421, Integrator::ndf(1e-3));
    assert_eq!(loose.outcome, tight.outcome);
    assert_relative_eq!(
        loose.piston_travel,
        tight.piston_travel,
        max_relative = 0.05
    );
}

/// The component bound stops cutting a step once the component it names
/// does not answer to a smaller step (`NdfSettings::component_bound`).
#[test]
fn the_component_bound_does_not_chase_an_error_that_does_not_fall_with_h() {
    let (loose, tight) = against_reference(
        GUN_648,
        Integrator::native(airgun::solve::Formula::Bdf, 1e-5, 1e-5),
    );
    assert_eq!(loose.outcome, tight.outcome);
    assert!(loose.stats.steps < 100_000, "{} steps", loose.stats.steps);
    assert_relative_eq!(
        loose.peaks.chamber_pressure.value,
        tight.peaks.chamber_pressure.value,
        max_relative = 1e-4
    );
}

/// Tsit45 that uses its step limit with its step held by stability is
/// finished by the NDF from where it stands (the benchmark at 1e-3 takes
/// 75,650 Tsit45 steps; here 2000 are allowed), step for step Tsit45's up
/// to the budget; and should an explicit method still fail, the advice is
/// the same method switching to the NDF where the gun is stiff, not
/// tighter tolerances (which only add steps on a stiff gun), and the
/// advised command fires within the same step limit.
#[test]
fn an_explicit_method_out_of_steps_hands_over_to_the_ndf_and_is_advised_to_switch() {
    let s = setup_with(&[]);
    let failed = ShotSettings {
        integrator: Integrator::adaptive(Method::Tsit45, LinearSolverKind::Bordered, 1e-3, 1e-3),
        max_steps: Some(2000),
        ..ShotSettings::default()
    };
    let model = s.model().expect("the benchmark");
    let shot = fire(&model, &failed).expect("the NDF finishes the shot");
    assert_eq!(shot.stats.switches, 1, "{:?}", shot.stats);
    let explicit = shot.stats.steps - shot.stats.stiff_steps;
    assert!((2000..=2075).contains(&explicit), "{:?}", shot.stats);
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    assert_eq!(shot.outcome, tight.outcome);
    assert_relative_eq!(
        shot.muzzle_velocity,
        tight.muzzle_velocity,
        max_relative = 1e-2
    );
    let advice = airgun::advice(&model, &failed);
    assert!(advice.contains("Tsit45 is explicit"), "{advice}");
    assert!(advice.contains("--integrator tsit45-ndf"), "{advice}");
    assert!(advice.contains("muzzle velocity"), "{advice}");
    assert!(!advice.contains("default tolerances"), "{advice}");
}

/// Campaign gun 0 (stiff: Tsit45 alone needs 3.5 million steps at 1e-5) with
/// plain Tsit45 and a budget of 20,000 steps: handed to the NDF, within 10 x
/// the tolerance of the NDF at 1e-9.
#[test]
fn plain_tsit45_on_a_stiff_gun_is_answered_within_its_tolerance() {
    let s = setup(GUN_0, &[]);
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    for tol in [1e-3, 1e-5] {
        let settings = ShotSettings {
            integrator: Integrator::adaptive(Method::Tsit45, LinearSolverKind::Bordered, tol, tol),
            max_steps: Some(20_000),
            ..ShotSettings::default()
        };
        let shot = fire(&s.model().expect("valid"), &settings).expect("fires");
        assert_eq!(shot.stats.switches, 1, "at {tol:e}: {:?}", shot.stats);
        assert_eq!(shot.outcome, tight.outcome, "at {tol:e}");
        assert_cheap_and_within_tolerance(&shot, &tight, tol, 40_000, "tsit45");
    }
}

/// With the piston at the wall the chamber's gas is far below its absolute
/// tolerance at 1e-2 and 1e-3, and a modal step could pass Newton's first
/// test with a negative chamber energy; retried smaller each time, the shot
/// took 1.55 million steps at 1e-2 (127 s) and more than the campaign's
/// 10^6 at 1e-3. The retry after a refused state iterates Newton properly
/// (`Attempt::refused`): measured 15,713 and 20,598 steps.
#[test]
fn a_refused_state_is_retried_with_a_newton_iteration_that_can_correct_it() {
    let s = setup(GUN_222, &[PINNED]);
    let tight = shoot(&s, Integrator::ndf(1e-9)).expect("fires at 1e-9");
    for tol in [1e-2, 1e-3] {
        let settings = ShotSettings {
            integrator: Integrator::Modal {
                rtol: tol,
                atol: tol,
            },
            max_steps: Some(200_000),
            ..ShotSettings::default()
        };
        let shot = fire(&s.model().expect("valid"), &settings).expect("fires");
        assert_cheap_and_within_tolerance(&shot, &tight, tol, 50_000, "modal");
    }
}

/// Issue 15's Tsit45 failures are stiff guns: campaign gun 0's breech
/// energy has a Jacobian eigenvalue of -1.8e10 /s, and Tsit45 needs 3.5
/// million steps at 1e-5. Tsit45 switching to the NDF where its step is
/// held by stability fires it at every tolerance in a few hundred steps,
/// within 10 x the tolerance of the NDF at 1e-9.
#[test]
fn tsit45_switching_to_the_ndf_fires_a_stiff_gun_in_few_steps() {
    for tol in [1e-3, 1e-5, 1e-7] {
        let (shot, tight) = against_reference(
            GUN_0,
            Integrator::Switching {
                rtol: tol,
                atol: tol,
            },
        );
        assert_eq!(shot.outcome, tight.outcome, "at {tol:e}");
        assert!(shot.stats.switches >= 1, "at {tol:e}: {:?}", shot.stats);
        assert_cheap_and_within_tolerance(&shot, &tight, tol, 20_000, "tsit45-ndf");
    }
}
