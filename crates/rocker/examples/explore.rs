use rocker::*;
fn main() {
    let st = Settings::default();
    let sw = Switch::vert();
    for i in 0..=20 {
        let a0 = 0.065 + 0.0015 * i as f64;
        let d = Drive::free(0.0);
        let r = run(&sw, &d, Start::At{alpha_rad: a0, beta_rad: 0.0, beta_dot_rad_s: 39.0}, &st, &mut NoTrace);
        match r { Ok(r) => println!("a0 {a0:.4}: {:?} t={:.4}ms bd={:.2} alpha_end {:.4} ad {:.2} s {:.3}mm minR {:.3}", r.outcome, r.end.t_s*1e3, r.end.beta_dot_rad_s, r.end.alpha_rad, r.end.alpha_dot_rad_s, r.end.s_m*1e3, r.min_contact_force_n),
          Err(e) => println!("a0 {a0}: {e}") }
    }
}
