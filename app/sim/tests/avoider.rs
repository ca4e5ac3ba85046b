//! The obstacle avoider flying a real mission: sonar pings off a pillar on the path, the
//! emergency waypoints round it, and the reference path taken up again (Magrino 1991
//! §III.B.4), with the world stood in for by an analytic ray caster.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::avoider::{Avoider, AvoiderEvent, AvoiderSpec};
use dynasim_sim::sensors::{Echo, RayCaster, Sensors, SensorsSpec};
use dynasim_sim::{Scenario, ScenarioRun};
use glam::DVec3;
use std::path::Path;

/// A vertical pillar from the surface to the floor.
struct Pillar {
    centre: DVec3,
    radius_m: f64,
}

impl RayCaster for Pillar {
    fn cast(&self, o: DVec3, d: DVec3, max: f64) -> Option<Echo> {
        // |o + t d − c|² = r² in the horizontal plane.
        let (oc, dh) = ((o - self.centre).truncate(), d.truncate());
        let a = dh.length_squared();
        let b = oc.dot(dh);
        let disc = b * b - a * (oc.length_squared() - self.radius_m * self.radius_m);
        if a < 1e-12 || disc < 0.0 {
            return None;
        }
        let t = (-b - disc.sqrt()) / a;
        let hit = o + d * t;
        let n = (hit - self.centre).truncate().normalize().extend(0.0);
        (t > 0.0 && t <= max).then_some(Echo {
            range_m: t,
            normal_ned: n,
        })
    }
}

#[test]
fn a_pillar_on_the_path_is_passed_and_the_path_taken_up_again() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 150.0\n[initial]\nz_m = 1.0\nu_mps = 0.6\nrpm = 600.0\n[mission]\nkind = \"waypoints\"\nlaw = \"los\"\nspeed_mps = 0.6\nlookahead_m = 3.0\n[[mission.waypoints]]\nx_m = 0.0\ny_m = 0.0\nz_m = 1.0\n[[mission.waypoints]]\nx_m = 80.0\ny_m = 0.0\nz_m = 1.0\n";
    let s = Scenario::from_toml(Path::new("pillar.toml"), text).unwrap_or_else(|e| panic!("{e}"));
    let mut r = ScenarioRun::new(&s);
    let pillar = Pillar {
        centre: DVec3::new(30.0, 0.3, 1.0),
        radius_m: 0.5,
    };
    let spec = SensorsSpec::default();
    let mut avoider = Avoider::new(AvoiderSpec::default(), &spec.sonar, s.model.spec.beam_m);
    let mut sensors = Sensors::new(spec, 7);
    let mut events = Vec::new();
    let mut nearest = f64::INFINITY;
    while !r.finished() {
        r.step().unwrap();
        let st = r.sim.state;
        sensors.update(r.sim.time_s(), r.sim.dt_s, &st, &pillar);
        let m = r.mission.as_mut().unwrap();
        let event = avoider.update(
            st.position_ned_m,
            &sensors.readings,
            &mut m.mission.follower,
            m.mission.law.as_mut(),
        );
        events.extend(event);
        let off = (st.position_ned_m - pillar.centre).truncate().length();
        nearest = nearest.min(off - pillar.radius_m);
    }
    // The pillar stands 0.3 m to starboard: it is passed to port, and the path taken up again.
    assert!(
        matches!(events.first(), Some(AvoiderEvent::Started { side, .. }) if *side < 0.0),
        "{events:?}"
    );
    assert!(
        matches!(events.last(), Some(AvoiderEvent::Rejoined { .. })),
        "{events:?}"
    );
    assert!(!avoider.avoiding());
    let half_beam = 0.5 * s.model.spec.beam_m;
    assert!(
        nearest > half_beam + 0.5,
        "kept clear of the pillar: {nearest} m"
    );
    let end = r.sim.state.position_ned_m;
    let m = r.mission.as_ref().unwrap();
    assert_eq!(
        m.mission.follower.segments.len(),
        1,
        "the reference path again"
    );
    assert!(
        end.x > 60.0 && end.y.abs() < 0.5,
        "back on the path at {end}"
    );
}
