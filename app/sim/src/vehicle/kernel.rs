//! The parts of the model's forces that loop over a vehicle's surfaces (cross-flow strips,
//! fins), specialised at load: laid out in pairs, so that the step evaluates two strips or two
//! fins at once (the compiler packs the pair's arithmetic, square roots and divisions
//! included, into one SIMD instruction each) and reads them with no bounds checks.
//!
//! Each pair's arithmetic is the generic evaluation's, operation for operation, and the sums
//! are taken strip by strip and fin by fin in the file's order, so the forces are the generic
//! evaluation's bit for bit (`tests/force_kernel.rs` checks it).

use super::{FinLift, Strip};
use crate::math::Vec6;
use glam::DVec3;

/// Two cross-flow strips (the second a copy of the first where the count is odd).
#[derive(Debug, Clone, Copy, PartialEq)]
struct StripPair {
    x_m: [f64; 2],
    ky: [f64; 2],
    kz: [f64; 2],
    /// How many of the two are real (1 or 2).
    count: usize,
}

/// Two fins' lifting surfaces ([`FinLift`]; the second a copy of the first where the count is
/// odd).
#[derive(Debug, Clone, Copy, PartialEq)]
struct FinPair {
    fin: [usize; 2],
    pos_m: [[f64; 2]; 3],
    axis: [[f64; 2]; 3],
    lift_gain: [f64; 2],
    drag_gain: [f64; 2],
    stall_rad: [f64; 2],
    incidence: [bool; 2],
    /// How many of the two are real (1 or 2).
    count: usize,
}

/// Pairs of `items`, the last one's second a copy of its first where the count is odd.
fn pairs<T: Copy, P>(items: &[T], pair: impl Fn([T; 2], usize) -> P) -> Vec<P> {
    items
        .chunks(2)
        .map(|c| pair([c[0], c[c.len() - 1]], c.len()))
        .collect()
}

/// The strips and fins of one vehicle, specialised (see the module's documentation).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForceKernel {
    strips: Vec<StripPair>,
    fins: Vec<FinPair>,
}

impl ForceKernel {
    /// The kernel for a model's strips and fins.
    pub fn new(strips: &[Strip], fin_lifts: &[FinLift]) -> ForceKernel {
        ForceKernel {
            strips: pairs(strips, |s, count| StripPair {
                x_m: s.map(|s| s.x_m),
                ky: s.map(|s| s.ky),
                kz: s.map(|s| s.kz),
                count,
            }),
            fins: pairs(fin_lifts, |l, count| FinPair {
                fin: l.map(|l| l.fin),
                pos_m: [
                    l.map(|l| l.position_m.x),
                    l.map(|l| l.position_m.y),
                    l.map(|l| l.position_m.z),
                ],
                axis: [
                    l.map(|l| l.force_axis.x),
                    l.map(|l| l.force_axis.y),
                    l.map(|l| l.force_axis.z),
                ],
                lift_gain: l.map(|l| l.lift_gain),
                drag_gain: l.map(|l| l.drag_gain),
                stall_rad: l.map(|l| l.stall_rad),
                incidence: l.map(|l| l.incidence),
                count,
            }),
        }
    }

    /// Cross-flow drag (body) for relative linear and angular velocities `vr`, `wr`: drag along
    /// each strip's cross-flow velocity; a strip without cross-flow (or with a NaN one) adds
    /// nothing.
    #[inline]
    pub fn crossflow(&self, vr: DVec3, wr: DVec3) -> Vec6 {
        let mut out = [0.0; 6];
        for p in &self.strips {
            let x = p.x_m;
            let vl = x.map(|x| vr.y + x * wr.z);
            let wl = x.map(|x| vr.z - x * wr.y);
            let ucf = [
                (vl[0] * vl[0] + wl[0] * wl[0]).sqrt(),
                (vl[1] * vl[1] + wl[1] * wl[1]).sqrt(),
            ];
            let flowing = ucf.map(|u| u > 0.0);
            let den = [
                if flowing[0] { ucf[0] } else { 1.0 },
                if flowing[1] { ucf[1] } else { 1.0 },
            ];
            let k = [
                (p.ky[0] * vl[0] * vl[0] + p.kz[0] * wl[0] * wl[0]) / den[0],
                (p.ky[1] * vl[1] * vl[1] + p.kz[1] * wl[1] * wl[1]) / den[1],
            ];
            let fy = [-k[0] * vl[0], -k[1] * vl[1]];
            let fz = [-k[0] * wl[0], -k[1] * wl[1]];
            for lane in 0..p.count {
                if flowing[lane] {
                    out[1] += fy[lane];
                    out[2] += fz[lane];
                    out[4] -= x[lane] * fz[lane];
                    out[5] += x[lane] * fy[lane];
                }
            }
        }
        out
    }

    /// Fin lift and drag as force and moment (body) for relative velocities `vr`, `wr` and
    /// the fins' effective deflections `fin_rad`: each fin as [`FinLift`] defines it.
    #[inline]
    pub fn fins(&self, vr: DVec3, wr: DVec3, fin_rad: &[f64]) -> (DVec3, DVec3) {
        let mut force_sum = DVec3::ZERO;
        let mut moment_sum = DVec3::ZERO;
        for p in &self.fins {
            let [px, py, pz] = p.pos_m;
            let [ax, ay, az] = p.axis;
            // Local flow: vr + wr × position.
            let lx = [
                vr.x + (wr.y * pz[0] - py[0] * wr.z),
                vr.x + (wr.y * pz[1] - py[1] * wr.z),
            ];
            let ly = [
                vr.y + (wr.z * px[0] - pz[0] * wr.x),
                vr.y + (wr.z * px[1] - pz[1] * wr.x),
            ];
            let lz = [
                vr.z + (wr.x * py[0] - px[0] * wr.y),
                vr.z + (wr.x * py[1] - px[1] * wr.y),
            ];
            let mut alpha = [fin_rad[p.fin[0]], fin_rad[p.fin[1]]];
            for lane in 0..2 {
                if p.incidence[lane] {
                    let along =
                        (lx[lane] * ax[lane]) + (ly[lane] * ay[lane]) + (lz[lane] * az[lane]);
                    alpha[lane] -= along.atan2(lx[lane].abs());
                }
                alpha[lane] = alpha[lane].clamp(-p.stall_rad[lane], p.stall_rad[lane]);
            }
            let q = [lx[0] * lx[0], lx[1] * lx[1]];
            let lift = [
                p.lift_gain[0] * alpha[0] * q[0],
                p.lift_gain[1] * alpha[1] * q[1],
            ];
            let drag = [
                p.drag_gain[0] * alpha[0] * alpha[0] * q[0] * lx[0].signum(),
                p.drag_gain[1] * alpha[1] * alpha[1] * q[1] * lx[1].signum(),
            ];
            // axis · lift − X · drag, component by component as the vector arithmetic has it.
            let fx = [
                ax[0] * lift[0] - 1.0 * drag[0],
                ax[1] * lift[1] - 1.0 * drag[1],
            ];
            let fy = [
                ay[0] * lift[0] - 0.0 * drag[0],
                ay[1] * lift[1] - 0.0 * drag[1],
            ];
            let fz = [
                az[0] * lift[0] - 0.0 * drag[0],
                az[1] * lift[1] - 0.0 * drag[1],
            ];
            // position × force.
            let mx = [py[0] * fz[0] - fy[0] * pz[0], py[1] * fz[1] - fy[1] * pz[1]];
            let my = [pz[0] * fx[0] - fz[0] * px[0], pz[1] * fx[1] - fz[1] * px[1]];
            let mz = [px[0] * fy[0] - fx[0] * py[0], px[1] * fy[1] - fx[1] * py[1]];
            for lane in 0..p.count {
                force_sum += DVec3::new(fx[lane], fy[lane], fz[lane]);
                moment_sum += DVec3::new(mx[lane], my[lane], mz[lane]);
            }
        }
        (force_sum, moment_sum)
    }
}
