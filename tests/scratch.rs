use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::quarter_car::Vehicle;
use inerterlab::model::strut::{Element, Strut};
use nalgebra::{DMatrix, SMatrix, Schur};
fn series(b: f64) -> Strut {
    let s = |e| Strut::new(e);
    s(Element::Parallel(vec![
        s(Element::Spring(22000.0)),
        s(Element::Series(vec![s(Element::Damper(1500.0)), s(Element::Inerter(b))])),
    ]))
}
#[test]
fn scratch() {
    let car = LinearQuarterCar::with_strut(&Vehicle::TABLE3, &series(200.0)).unwrap();
    let a = car.a.clone();
    let n = 200_000;
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        let mut m = a.clone();
        m[(0, 0)] += i as f64 * 1e-12;
        let s = Schur::try_new(m, f64::EPSILON, 500).unwrap();
        acc += s.unpack().1[(0, 0)];
    }
    println!("dyn {:?} per", t.elapsed() / n);
    let sa: SMatrix<f64, 5, 5> = SMatrix::from_fn(|r, c| a[(r, c)]);
    let t = std::time::Instant::now();
    for i in 0..n {
        let mut m = sa;
        m[(0, 0)] += i as f64 * 1e-12;
        let s = Schur::try_new(m, f64::EPSILON, 500).unwrap();
        acc += s.unpack().1[(0, 0)];
    }
    println!("static {:?} per {acc}", t.elapsed() / n);
    let t = std::time::Instant::now();
    for i in 0..n {
        let car = LinearQuarterCar::with_strut(&Vehicle::TABLE3, &series(200.0 + i as f64 * 1e-9)).unwrap();
        acc += car.a[(0, 0)];
    }
    println!("with_strut {:?} per {acc}", t.elapsed() / n);
    let _ = DMatrix::<f64>::zeros(1, 1);
}
