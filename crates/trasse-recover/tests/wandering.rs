//! Tracks that follow no road: one that wanders back on itself (800 points 2 m apart
//! whose heading takes a random walk of 0.05 rad per step, with 0.5 m of noise), whose
//! foot points are far from monotone, which once sliced the sequential
//! initialisation's feet backwards (a panic); and positions 20 m apart with 15 m of
//! noise, whose alignment can only miss them.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

#[test]
fn a_wandering_track_is_recovered_without_a_panic() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(24);
    let (turn, noise) = (Normal::new(0.0, 0.05).unwrap(), Normal::new(0.0, 0.5).unwrap());
    let (mut e, mut n, mut heading) = (0.0f64, 0.0f64, 0.0f64);
    let (mut east, mut north) = (Vec::new(), Vec::new());
    for _ in 0..800 {
        heading += turn.sample(&mut rng);
        e += 2.0 * heading.sin();
        n += 2.0 * heading.cos();
        east.push(e + noise.sample(&mut rng));
        north.push(n + noise.sample(&mut rng));
    }
    let r = trasse_recover::recover_points(&east, &north, None, None, &Default::default()).unwrap();
    let length_m = r.alignment.length_m();
    println!(
        "{} elements, {length_m:.1} m, residual RMS {:.3} m",
        r.alignment.elements.len(),
        r.residual_rms_m
    );
    assert!(r.residual_rms_m < 2.0, "{}", r.residual_rms_m);
    assert!((length_m - 1598.0).abs() < 40.0, "{length_m}");
}

#[test]
fn positions_noisier_than_their_spacing_give_an_error_not_an_alignment() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let noise = Normal::new(0.0, 15.0).unwrap();
    let east: Vec<f64> = (0..60).map(|i| 20.0 * i as f64 + noise.sample(&mut rng)).collect();
    let north: Vec<f64> = (0..60).map(|_| noise.sample(&mut rng)).collect();
    let e = trasse_recover::recover_points(&east, &north, None, None, &Default::default()).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("the best alignment found misses it by") && text.contains("within 10 m"), "{text}");
}
