//! The hull against the collision world: its translation swept from the old position to the
//! new (stop at the first surface and slide), overlaps pushed out by a small move and turn of
//! the whole hull weighted by M⁻¹, then inelastic, frictionless impulses through M⁻¹ at the
//! hull points on a surface ([`CollisionWorld::respond`]); the hull points, the contacts.

#[allow(unused_imports)]
use super::*;

/// A collision of the vehicle with the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Where the vehicle's origin was after the contact was resolved (m, NED).
    pub position_ned_m: DVec3,
    /// What it struck.
    pub surface: Surface,
    /// Unit normal of the surface, pointing out of it towards the vehicle (NED).
    pub normal_ned: DVec3,
    /// Speed into the surface at impact (m/s, positive) of the hull point that struck it
    /// (its motion with the hull's turning included).
    pub normal_speed_mps: f64,
}

/// The vehicle's hull as the collision world meets it: a box along the body axes, centred on
/// the body origin, and the vehicle's inverse mass matrix `(M_RB + M_A)⁻¹` (body frame, the
/// order of ν), through which a contact's impulse changes its velocities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    /// Half the length, beam and height (m, body x, y, z).
    pub half_extents_m: DVec3,
    /// `(M_RB + M_A)⁻¹`.
    pub m_inv: Mat6,
}

impl Hull {
    /// The hull of a vehicle: its `length_m`, `beam_m` and `height_m` box and its mass.
    pub fn of(model: &VehicleModel) -> Hull {
        let v = &model.spec;
        Hull {
            half_extents_m: 0.5 * DVec3::new(v.length_m, v.beam_m, v.height_m),
            m_inv: model.m_inv,
        }
    }

    /// The hull points tried against every surface besides the deepest point of each (body
    /// frame, m): the eight corners and, along the four long edges, five points between.
    fn probe_points(&self) -> impl Iterator<Item = DVec3> + '_ {
        let h = self.half_extents_m;
        let corners = (0..8).map(move |k| {
            let s = |bit: u32| if k & (1 << bit) == 0 { -1.0 } else { 1.0 };
            DVec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)
        });
        let edges = (0..4).flat_map(move |e| {
            let (sy, sz) = (
                if e & 1 == 0 { -1.0 } else { 1.0 },
                if e & 2 == 0 { -1.0 } else { 1.0 },
            );
            (1..EDGE_POINTS + 1).map(move |i| {
                let x = -h.x + 2.0 * h.x * i as f64 / (EDGE_POINTS + 1) as f64;
                DVec3::new(x, sy * h.y, sz * h.z)
            })
        });
        corners.chain(edges)
    }
}

/// Points tried along each long edge of the hull, between its corners.
const EDGE_POINTS: usize = 5;
/// Position passes: each moves the hull out of its deepest overlap.
const POSITION_PASSES: usize = 32;
/// An overlap at most this deep is left alone (m).
const DEPTH_TOLERANCE_M: f64 = 1e-6;
/// How far clear of a surface a pass leaves the point it moves (m).
const CLEARANCE_M: f64 = 1e-5;
/// Hull points this close to a surface (m) take part in the velocity impulses.
const VELOCITY_MARGIN_M: f64 = 1e-3;
/// Sweeps of the impulse solver over the contact points.
const VELOCITY_PASSES: usize = 16;

/// A hull point against one surface.
#[derive(Debug, Clone, Copy)]
struct Touch {
    /// The point (body frame, from the body origin; m).
    r_body_m: DVec3,
    /// Out of the surface, towards the hull (NED).
    normal_ned: DVec3,
    /// How deep the point is inside the surface (m; negative: clear of it by that much).
    depth_m: f64,
    surface: Surface,
}

impl Touch {
    /// The Jacobian row of the point's speed along the normal, `J ν` (body frame), and
    /// `M⁻¹ Jᵀ`. The hull is a body of revolution about its x axis: a frictionless push on it
    /// passes through that axis, so it has no rolling moment (and rolling moves no point of a
    /// round hull into a surface). The collision box's corners stand in for the round hull's
    /// points, so their lever arm about the axis is dropped: with it, a strike converted the
    /// energy of the approach into roll (the soak saw 20 rad/s after a grazing contact).
    fn jacobian(&self, q: DQuat, m_inv: &Mat6) -> (Vec6, Vec6) {
        let n = q.conjugate() * self.normal_ned;
        let a = self.r_body_m.cross(n);
        let j = [n.x, n.y, n.z, 0.0, a.y, a.z];
        (j, mat6_mul_vec(m_inv, &j))
    }
}

fn dot6(a: &Vec6, b: &Vec6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl CollisionWorld {
    /// The first collider the vehicle's box (half extents along its body axes) meets moving from
    /// `from` to `to` (translation swept, attitude of `to`): the fraction of the move done, the
    /// outward normal and the surface.
    pub fn sweep(
        &self,
        half_extents_m: DVec3,
        from: DVec3,
        to: DVec3,
        world_from_body: DQuat,
    ) -> Option<(f64, DVec3, Surface)> {
        use rapier3d_f64::parry::query::{cast_shapes, ShapeCastOptions};
        use rapier3d_f64::parry::shape::Cuboid;
        let hull = Cuboid::new(half_extents_m);
        let pose = rapier3d_f64::math::Pose::from_parts(from, world_from_body);
        let motion = to - from;
        let mut best: Option<(f64, DVec3, Surface)> = None;
        for &(h, surface) in &self.surfaces {
            let Some(c) = self.colliders.get(h) else {
                continue;
            };
            // A hull already touching a surface and moving away from it is free (a turning hull
            // that swung in is pushed out afterwards); normals are wanted even at time 0.
            let options = ShapeCastOptions {
                max_time_of_impact: 1.0,
                stop_at_penetration: false,
                compute_impact_geometry_on_penetration: true,
                ..ShapeCastOptions::default()
            };
            if let Ok(Some(hit)) = cast_shapes(
                c.position(),
                DVec3::ZERO,
                c.shape(),
                &pose,
                motion,
                &hull,
                options,
            ) {
                if best.is_none_or(|b| hit.time_of_impact < b.0) {
                    let normal = (c.position().rotation * hit.normal1).normalize_or_zero();
                    best = Some((hit.time_of_impact, normal, surface));
                }
            }
        }
        best
    }

    /// Resolves the hull's contacts at the end of a physics step that moved the vehicle's
    /// origin from `before_ned_m` to `state`'s position (NED): `state` is corrected in place.
    ///
    /// 1. The translation is swept (at the attitude of the step's end): a hull that would pass
    ///    into a surface stops on it and keeps only the part of its move along it.
    /// 2. Whatever still overlaps (a turning hull swings its ends into a surface) is pushed
    ///    out, the deepest overlap first, each push a small move and turn of the whole hull
    ///    along `M⁻¹ Jᵀ`, J the overlapping point's normal row, so a nose pressed into the
    ///    floor turns up as much as the body rises, as an impulse there would make it.
    /// 3. The hull points on a surface take inelastic, frictionless impulses, `Δν = M⁻¹ Jᵀ λ`
    ///    with every `λ ≥ 0`, until none of them moves into its surface (projected
    ///    Gauss–Seidel from `λ = 0`). Each such update lowers the kinetic energy
    ///    `½ νᵀ M ν` (it minimises `½ λᵀ J M⁻¹ Jᵀ λ + λᵀ J ν`, the change of the energy, one
    ///    `λ` at a time), so a contact never adds energy, however many points share it.
    ///
    /// Returns the contact, if the hull struck or overlapped anything: the surface struck
    /// hardest (by the speed of its point into it), or the deepest overlap.
    pub fn respond(
        &self,
        hull: &Hull,
        before_ned_m: DVec3,
        state: &mut VehicleState,
    ) -> Option<Contact> {
        let half = hull.half_extents_m;
        let after = state.position_ned_m;
        let mut q = state.world_from_body;
        let mut struck: Option<(DVec3, Surface)> = None;
        let mut p = match self.sweep(half, before_ned_m, after, q) {
            None => after,
            Some((toi, n, surface)) => {
                struck = Some((n, surface));
                // Stop at the contact, then slide: what is left of the move, without its part
                // into the surface.
                let contact = before_ned_m + (after - before_ned_m) * toi;
                let rest = (after - before_ned_m) * (1.0 - toi);
                let slide = rest - n * rest.dot(n).min(0.0);
                match self.sweep(half, contact, contact + slide, q) {
                    None => contact + slide,
                    Some((t2, _, _)) => contact + slide * t2,
                }
            }
        };
        for _ in 0..POSITION_PASSES {
            let Some(t) = self
                .touches(hull, p, q, 0.0)
                .into_iter()
                .max_by(|a, b| a.depth_m.total_cmp(&b.depth_m))
            else {
                break;
            };
            if t.depth_m <= DEPTH_TOLERANCE_M {
                break;
            }
            struck = struck.or(Some((t.normal_ned, t.surface)));
            let (j, wj) = t.jacobian(q, &hull.m_inv);
            let mu = (t.depth_m + CLEARANCE_M) / dot6(&j, &wj);
            p += q * DVec3::new(wj[0], wj[1], wj[2]) * mu;
            q = (q * DQuat::from_scaled_axis(DVec3::new(wj[3], wj[4], wj[5]) * mu)).normalize();
        }
        let touches = self.touches(hull, p, q, VELOCITY_MARGIN_M);
        let rows: Vec<(Vec6, Vec6, f64)> = touches
            .iter()
            .map(|t| {
                let (j, wj) = t.jacobian(q, &hull.m_inv);
                let a = dot6(&j, &wj);
                (j, wj, a)
            })
            .collect();
        let mut nu = state.nu;
        // The hardest-struck point: its speed into its surface before any impulse.
        let hardest = touches
            .iter()
            .zip(&rows)
            .map(|(t, (j, _, _))| (t, -dot6(j, &nu)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let mut lambda = vec![0.0; rows.len()];
        for _ in 0..VELOCITY_PASSES {
            for ((j, wj, a), l) in rows.iter().zip(lambda.iter_mut()) {
                let next = (*l - dot6(j, &nu) / a).max(0.0);
                let d = next - *l;
                if d != 0.0 {
                    for (v, w) in nu.iter_mut().zip(wj) {
                        *v += w * d;
                    }
                    *l = next;
                }
            }
        }
        state.position_ned_m = p;
        state.world_from_body = q;
        state.nu = nu;
        let contact = match (hardest, struck) {
            (Some((t, speed)), _) if speed > 0.0 => Some((t.normal_ned, t.surface, speed)),
            (_, Some((n, surface))) => Some((n, surface, 0.0)),
            _ => None,
        };
        contact.map(|(normal_ned, surface, speed)| Contact {
            position_ned_m: p,
            surface,
            normal_ned,
            normal_speed_mps: speed,
        })
    }

    /// The hull (at `p`, turned by `q`) against every surface within `margin_m` of it: for
    /// each collider its deepest point and every probe point inside it or within the margin.
    fn touches(&self, hull: &Hull, p: DVec3, q: DQuat, margin_m: f64) -> Vec<Touch> {
        use rapier3d_f64::parry::query::contact;
        use rapier3d_f64::parry::shape::Cuboid;
        let half = hull.half_extents_m;
        let cuboid = Cuboid::new(half);
        let pose = rapier3d_f64::math::Pose::from_parts(p, q);
        let reach = half.length() + margin_m;
        let mut out = Vec::new();
        for (&(h, surface), aabb) in self.surfaces.iter().zip(&self.aabbs) {
            let Some(c) = self.colliders.get(h) else {
                continue;
            };
            if (p - p.clamp(aabb.0, aabb.1)).length() > reach {
                continue;
            }
            if let Ok(Some(k)) = contact(c.position(), c.shape(), &pose, &cuboid, margin_m) {
                let n = k.normal1.normalize_or_zero();
                if n != DVec3::ZERO {
                    out.push(Touch {
                        r_body_m: q.conjugate() * (k.point2 - p),
                        normal_ned: n,
                        depth_m: -k.dist,
                        surface,
                    });
                }
            }
            for r in hull.probe_points() {
                let at = p + q * r;
                let found = match c.shape().as_heightfield() {
                    Some(field) => heightfield_depth(field, c.position(), at),
                    _ => {
                        let proj = c.shape().project_point(c.position(), at, true);
                        let gap = proj.point - at;
                        let d = gap.length();
                        if d > 1e-9 {
                            Some(if proj.is_inside {
                                (d, gap / d)
                            } else {
                                (-d, -gap / d)
                            })
                        } else {
                            // On the boundary: the normal from a point a micrometre back
                            // towards the hull's centre, which is outside the collider.
                            let back = at + (p - at).normalize_or_zero() * 1e-6;
                            let proj = c.shape().project_point(c.position(), back, true);
                            let out = (back - proj.point).normalize_or_zero();
                            (out != DVec3::ZERO).then_some((0.0, out))
                        }
                    }
                };
                if let Some((depth_m, normal_ned)) = found.filter(|f| f.0 > -margin_m) {
                    out.push(Touch {
                        r_body_m: r,
                        normal_ned,
                        depth_m,
                        surface,
                    });
                }
            }
        }
        out
    }
}

/// How deep a point (NED) is below a heightfield's surface (its triangle under the point),
/// along the triangle's normal, and that normal (NED, up out of the floor); `None` outside the
/// field, which spans the grid's cell centres.
fn heightfield_depth(
    field: &HeightField,
    pose: &rapier3d_f64::math::Pose,
    at: DVec3,
) -> Option<(f64, DVec3)> {
    let local = pose.inverse_transform_point(at);
    let (i, j) = field.cell_at_point(local)?;
    let (first, second) = field.triangles_at(i, j);
    for t in [first, second].into_iter().flatten() {
        // Barycentric coordinates of the point's projection on the field's plane (x, z).
        let (ab, ac, ap) = (t.b - t.a, t.c - t.a, local - t.a);
        let det = ab.x * ac.z - ac.x * ab.z;
        if det.abs() < 1e-15 {
            continue;
        }
        let u = (ap.x * ac.z - ac.x * ap.z) / det;
        let v = (ab.x * ap.z - ap.x * ab.z) / det;
        if u < -1e-9 || v < -1e-9 || u + v > 1.0 + 1e-9 {
            continue;
        }
        let height = t.a.y + u * ab.y + v * ac.y;
        let mut n = ab.cross(ac).normalize_or_zero();
        if n.y < 0.0 {
            n = -n;
        }
        return Some(((height - local.y) * n.y, pose.rotation * n));
    }
    None
}

#[cfg(test)]
mod obstacle_tests {
    use super::*;

    #[test]
    fn rays_meet_each_obstacle_shape_at_its_surface() {
        let mut w = CollisionWorld::open_water();
        w.add_obstacles(&[
            ObstacleSpec::Box {
                centre_ned_m: [10.0, 0.0, 0.0],
                size_m: [2.0, 4.0, 2.0],
                yaw_deg: 0.0,
            },
            ObstacleSpec::Cylinder {
                centre_ned_m: [0.0, 10.0, 0.0],
                radius_m: 1.0,
                height_m: 4.0,
            },
            ObstacleSpec::Sphere {
                centre_ned_m: [0.0, -10.0, 0.0],
                radius_m: 2.0,
            },
            // A box turned 45°: its corner points at the origin.
            ObstacleSpec::Box {
                centre_ned_m: [-10.0, 0.0, 0.0],
                size_m: [2.0, 2.0, 2.0],
                yaw_deg: 45.0,
            },
        ]);
        let o = DVec3::ZERO;
        let hit = |d: DVec3| w.cast_ray(o, d, 50.0).expect("a hit");
        let b = hit(DVec3::X);
        assert!((b.distance_m - 9.0).abs() < 1e-9 && b.surface == Surface::Obstacle(0));
        let c = hit(DVec3::Y);
        assert!((c.distance_m - 9.0).abs() < 1e-9 && c.surface == Surface::Obstacle(1));
        // The cylinder is vertical: 2 m tall either side of z = 0, so a ray at z = 1.9 hits it
        // and one at z = 2.1 passes over.
        assert!(w
            .cast_ray(DVec3::new(0.0, 0.0, 1.9), DVec3::Y, 50.0)
            .is_some());
        assert!(w
            .cast_ray(DVec3::new(0.0, 0.0, 2.1), DVec3::Y, 50.0)
            .is_none());
        let s = hit(-DVec3::Y);
        assert!((s.distance_m - 8.0).abs() < 1e-9 && s.surface == Surface::Obstacle(2));
        let t = hit(-DVec3::X);
        assert!(
            (t.distance_m - (10.0 - 2f64.sqrt())).abs() < 1e-9,
            "corner at {}",
            t.distance_m
        );
        assert!(w.cast_ray(o, DVec3::Z, 50.0).is_none(), "open water below");
    }

    #[test]
    fn a_hull_turned_into_the_floor_is_pushed_out() {
        let w = CollisionWorld::for_terrain(&Terrain::Pool(crate::pool::Pool));
        let mut m_inv = [[0.0; 6]; 6];
        for (i, row) in m_inv.iter_mut().enumerate() {
            row[i] = if i < 3 { 1.0 / 50.0 } else { 1.0 / 10.0 };
        }
        let hull = Hull {
            half_extents_m: DVec3::new(1.0, 0.2, 0.13),
            m_inv,
        };
        // Level, 5 cm above the deep floor at 2.29 m: nothing to do.
        let p = DVec3::new(9.0, 8.0, POOL_DEEP_M - 0.13 - 0.05);
        let mut level = VehicleState {
            position_ned_m: p,
            world_from_body: DQuat::IDENTITY,
            nu: [0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
        };
        assert_eq!(w.respond(&hull, p, &mut level), None);
        assert_eq!(level.position_ned_m, p);
        // Pitched 20° nose down, the nose would be 0.34 m below the floor: pushed out, though
        // the translation was nil, and reported as a floor contact.
        let mut nose_down = VehicleState {
            world_from_body: DQuat::from_rotation_y(-20f64.to_radians()),
            ..level
        };
        let c = w.respond(&hull, p, &mut nose_down).expect("a contact");
        assert_eq!(c.surface, Surface::Floor);
        assert!(c.normal_ned.z < -0.99, "normal up: {}", c.normal_ned);
        let deepest = w
            .touches(
                &hull,
                nose_down.position_ned_m,
                nose_down.world_from_body,
                0.0,
            )
            .into_iter()
            .fold(0.0_f64, |d, t| d.max(t.depth_m));
        assert!(deepest <= DEPTH_TOLERANCE_M, "still {deepest} m inside");
        let nose =
            nose_down.position_ned_m + nose_down.world_from_body * DVec3::new(1.0, 0.0, 0.13);
        assert!(nose.z <= POOL_DEEP_M + 1e-4, "nose at {nose}");
    }
}
