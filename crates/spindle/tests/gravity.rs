//! Gravity: the weight `M a_g` of the model's masses, against closed forms on the
//! Jeffcott rotor (a 10 kg disk at mid-span of a nearly massless shaft on springs).

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

const G: f64 = 9.81;

fn jeffcott(gravity: &str) -> SpindleSystem {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/spindles/jeffcott.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let text = format!("gravity = {gravity}\n{text}");
    let model = Model::parse(&text, "jeffcott.toml").unwrap();
    SpindleSystem::build(&model, &Catalogue::builtin(), &[]).unwrap()
}

#[test]
fn the_weight_is_the_mass_times_g_and_the_disk_sags_by_mg_over_k() {
    let mut sys = jeffcott("[0.0, -9.81, 0.0]");
    let f = sys.static_load();
    // every translational DOF's load summed: the total weight, shaft (1 kg/m^3, 20 mm,
    // 0.5 m) and disk (10 kg); the consistent nodal loads of a uniform beam sum exactly
    let m_shaft = 1.0 * std::f64::consts::PI * 0.02f64.powi(2) / 4.0 * 0.5;
    let uy: Vec<usize> = (0..sys.n_dof()).filter(|&i| sys.describe_dof(i).ends_with(":y")).collect();
    assert!(!uy.is_empty());
    let fy: f64 = uy.iter().map(|&i| f[i]).sum();
    assert!((fy + (10.0 + m_shaft) * G).abs() < 1e-10 * 10.0 * G, "{fy}");
    // the disk's static sag: m g / k with 1/k = L^3 / (48 E I) + 1 / (2 k_b) (the shaft's
    // own weight, 1.6e-5 of the disk's and partly carried straight to the supports, is
    // the only difference: tolerance 5e-5 relative)
    let (l, e, d, kb): (f64, f64, f64, f64) = (0.5, 2.1e11, 0.02, 1e6);
    let i_area = std::f64::consts::PI * d.powi(4) / 64.0;
    let k = 1.0 / (l.powi(3) / (48.0 * e * i_area) + 1.0 / (2.0 * kb));
    let st = sys.solve_static(0.0).unwrap();
    let disk = sys.dof(&sys.model.point("shaft@0.25", "test").unwrap(), fe_core::Dof::Uy).unwrap();
    let sag = st.x[disk];
    let expected = -10.0 * G / k;
    assert!((sag - expected).abs() < 5e-5 * expected.abs(), "sag {sag} m, closed form {expected} m");
    // no lateral load in z, no axial load
    let uz: f64 = (0..sys.n_dof()).filter(|&i| sys.describe_dof(i).ends_with(":z")).map(|i| f[i].abs()).sum();
    assert_eq!(uz, 0.0);
}

#[test]
fn without_gravity_nothing_changes_and_bad_values_are_refused() {
    let sys = jeffcott("[0.0, 0.0, 0.0]");
    assert!(sys.static_load().iter().all(|v| *v == 0.0));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/spindles/jeffcott.toml");
    let text = std::fs::read_to_string(path).unwrap();
    for (g, needle) in [("[0.0, nan, 0.0]", "gravity"), ("[0.0, 1e9, 0.0]", "gravity"), ("[0.0, 1.0]", "gravity")] {
        let e = Model::parse(&format!("gravity = {g}\n{text}"), "m.toml").unwrap_err().to_string();
        assert!(e.contains(needle), "{g}: {e}");
    }
}
