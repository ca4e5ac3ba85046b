//! The force kernel (`vehicle::kernel`: strips and fins in pairs) against the generic
//! evaluation it replaced, bit for bit, for every built-in vehicle and for made-up surfaces (an
//! odd count, local incidence, two strips' worth of pairs), at states with zeros in them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use dynasim_sim::catalog::{builtin_text, BUILTIN};
use dynasim_sim::environment::Water;
use dynasim_sim::math::Vec6;
use dynasim_sim::vehicle::kernel::ForceKernel;
use dynasim_sim::vehicle::{FinLift, Strip};
use dynasim_sim::VehicleModel;
use glam::DVec3;

use rand::{Rng, SeedableRng};
use std::path::Path;

/// The cross-flow drag as the generic evaluation had it, strip by strip.
fn crossflow_generic(strips: &[Strip], vr: DVec3, wr: DVec3) -> Vec6 {
    let mut crossflow = [0.0; 6];
    for s in strips {
        let vl = vr.y + s.x_m * wr.z;
        let wl = vr.z - s.x_m * wr.y;
        let ucf = (vl * vl + wl * wl).sqrt();
        if ucf > 0.0 {
            let k = (s.ky * vl * vl + s.kz * wl * wl) / ucf;
            let fy = -k * vl;
            let fz = -k * wl;
            crossflow[1] += fy;
            crossflow[2] += fz;
            crossflow[4] -= s.x_m * fz;
            crossflow[5] += s.x_m * fy;
        }
    }
    crossflow
}

/// The fins' force and moment as the generic evaluation had them, fin by fin.
fn fins_generic(lifts: &[FinLift], vr: DVec3, wr: DVec3, fin_rad: &[f64]) -> Vec6 {
    let mut fin_force = DVec3::ZERO;
    let mut fin_moment = DVec3::ZERO;
    for l in lifts {
        let local = vr + wr.cross(l.position_m);
        let ux = local.x;
        let mut alpha = fin_rad[l.fin];
        if l.incidence {
            alpha -= local.dot(l.force_axis).atan2(ux.abs());
        }
        alpha = alpha.clamp(-l.stall_rad, l.stall_rad);
        let q = ux * ux;
        let force = l.force_axis * (l.lift_gain * alpha * q)
            - DVec3::X * (l.drag_gain * alpha * alpha * q * ux.signum());
        fin_force += force;
        fin_moment += l.position_m.cross(force);
    }
    dynasim_sim::math::join6(fin_force, fin_moment)
}

fn bits(v: &Vec6) -> [u64; 6] {
    v.map(f64::to_bits)
}

#[test]
fn kernel_equals_generic() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for (name, _) in BUILTIN {
        let text = builtin_text(name).expect("built-in");
        let m = VehicleModel::from_toml(Path::new(name), text, Water::default())
            .expect("built-in loads");
        let k = &m.kernel;
        // Strips many enough to use two chunks, beside the vehicle's own.
        let many: Vec<Strip> = (0..37)
            .map(|i| Strip {
                x_m: -1.0 + 0.05 * i as f64,
                ky: 3.0 + 0.1 * i as f64,
                kz: 5.0 - 0.1 * i as f64,
            })
            .collect();
        // Five fins (an odd count), some with local incidence, at odd angles.
        let odd: Vec<FinLift> = (0..5)
            .map(|i| FinLift {
                fin: 4 - i,
                position_m: DVec3::new(-0.9 + 0.1 * i as f64, 0.2 - 0.1 * i as f64, 0.05),
                force_axis: DVec3::new(0.1 * i as f64, 0.6, -0.8).normalize(),
                lift_gain: 40.0 + i as f64,
                drag_gain: 3.0 - 0.2 * i as f64,
                incidence: i % 2 == 0,
                stall_rad: 0.3,
            })
            .collect();
        let many_k = ForceKernel::new(&many, &odd);
        for trial in 0..2000 {
            let mut nu = [0.0_f64; 6];
            for (i, x) in nu.iter_mut().enumerate() {
                // Zeros (a vehicle at rest, a pure turn) as well as any value.
                *x = if trial % 5 == i % 5 {
                    0.0
                } else {
                    rng.random_range(-3.0..3.0)
                };
            }
            let vr = DVec3::new(nu[0], nu[1], nu[2]);
            let wr = DVec3::new(nu[3], nu[4], nu[5]);
            assert_eq!(
                bits(&k.crossflow(vr, wr)),
                bits(&crossflow_generic(&m.strips, vr, wr)),
                "{name}"
            );
            let mut fin_rad = [0.0; dynasim_sim::vehicle::terms::MAX_FINS];
            for x in fin_rad.iter_mut() {
                *x = rng.random_range(-0.5..0.5);
            }
            let (ff, fm) = k.fins(vr, wr, &fin_rad);
            assert_eq!(
                bits(&dynasim_sim::math::join6(ff, fm)),
                bits(&fins_generic(&m.fin_lifts, vr, wr, &fin_rad)),
                "{name}"
            );
            let (ff, fm) = many_k.fins(vr, wr, &fin_rad);
            assert_eq!(
                bits(&dynasim_sim::math::join6(ff, fm)),
                bits(&fins_generic(&odd, vr, wr, &fin_rad)),
                "{name}"
            );
            assert_eq!(
                bits(&many_k.crossflow(vr, wr)),
                bits(&crossflow_generic(&many, vr, wr)),
                "{name}"
            );
        }
    }
}
