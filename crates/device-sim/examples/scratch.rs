//! Scratch experiments (not committed).
use device_sim::record;
use device_sim::stability::*;
use device_sim::wall1d::*;
use wtdr_core::velocity::Estimator;
fn main() {
    for est in [
        Estimator::Tustin,
        Estimator::Backward,
        Estimator::Filtered { cutoff_hz: 100.0 },
        Estimator::Filtered { cutoff_hz: 30.0 },
    ] {
        for cpu in [1.6e7f32, 1e5] {
            let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
            p.controller.estimator = est;
            p.controller.counts_per_unit = cpu;
            p.controller.wall_position = 0.5;
            p.hand = Hand::Force(0.0);
            p.v0 = 0.05;
            let mut s = Wall1d::new(&p).unwrap();
            let t = record(&mut s, 2.0, 1);
            let f = t.column("f").unwrap();
            let x = t.column("xdot").unwrap();
            let amp = |a: usize, b: usize| f[a..b].iter().map(|v| v.abs()).fold(0.0, f64::max);
            let mut q = p;
            q.controller.stiffness = 1e-6;
            println!("free {est:?} cpu {cpu}: |f| 0-0.1s {:.3e} 0.9-1s {:.3e} 1.9-2s {:.3e} v_end {:.4e} rho(k~0) {:?}", amp(1,100), amp(900,1000), amp(1900,2000), x[x.len()-1], closed_loop_radius(&q).unwrap());
            // release
            let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
            p.controller.estimator = est;
            p.controller.counts_per_unit = cpu;
            p.hand = Hand::Force(0.0);
            p.x0 = 3e-4;
            let mut s = Wall1d::new(&p).unwrap();
            let t = record(&mut s, 2.0, 1);
            let f = t.column("f").unwrap();
            let amp = |a: usize, b: usize| f[a..b].iter().map(|v| v.abs()).fold(0.0, f64::max);
            let e = t
                .column("energy")
                .unwrap()
                .iter()
                .cloned()
                .fold(f64::MAX, f64::min);
            println!(
                "   release: x_end {:.4e} v_end {:.4e} |f| 0.9-1 {:.3e} 1.9-2 {:.3e} minE {e:.3e}",
                t.last("x"),
                t.last("xdot"),
                amp(900, 1000),
                amp(1900, 2000)
            );
        }
    }
}
