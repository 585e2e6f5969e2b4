use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::metrics::*;
use inerterlab::model::quarter_car::*;
fn main() {
    for d in [FlywheelDesign::TABLE2, FlywheelDesign::TABLE4] {
        let (lo, hi) = d.inertance_range();
        println!(
            "b range {lo:.3} {hi:.3} stop {:.3} crit {:.3} warn {:?}",
            d.stop_speed(),
            d.critical_speed(),
            d.check()
        );
    }
    for (name, inr) in [
        ("none", Inerter::None),
        ("passive", Inerter::Passive { inertance: 6.0 }),
        ("var", Inerter::Variable { flywheel: FlywheelDesign::TABLE4 }),
    ] {
        for dur in [2.0, 3.0, 4.0, 5.0, 6.0, 10.0] {
            for fs in [100.0, 1000.0, 10000.0] {
                let mut s = Simulation::paper(inr);
                s.duration = dur;
                s.sample_rate = fs;
                let r = simulate(&s).unwrap();
                let m = MetricSettings::default();
                let ba = SignalMetrics::of(&r.time, &r.body_acceleration, &m);
                let dtl = SignalMetrics::of(&r.time, &r.dynamic_tire_load, &m);
                let ba_rms_skip0 = rms(&r.body_acceleration[1..]);
                let dtl_rms_skip0 = rms(&r.dynamic_tire_load[1..]);
                println!("{name} T={dur} fs={fs}: BA rms {:.5} ({:.5}) DTL rms {:.3} ({:.3}) | BA rise {:.4}ms set {:.3} os {:.3} | DTL rise {:.4}ms set {:.3} os {:.3} steps {}",
                  ba.rms, ba_rms_skip0, dtl.rms, dtl_rms_skip0, ba.rise_time*1e3, ba.settling_time, ba.overshoot, dtl.rise_time*1e3, dtl.settling_time, dtl.overshoot, r.stats.accepted);
            }
        }
    }
}
