//! Write a crowd scenario (`cavoid::generators::crowd`) for the large-scenario figures:
//! `cargo run --release -p cavoid-tools --bin make_crowd -- N FILE.json [n] [neighbours] [horizon]`.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 3 {
        eprintln!("usage: make_crowd N FILE.json [dimension=2] [neighbours=6] [horizon=1]");
        std::process::exit(2);
    }
    let na: usize = a[1].parse().expect("N");
    let n: usize = a.get(3).map_or(2, |s| s.parse().expect("dimension"));
    let nb: f64 = a.get(4).map_or(6.0, |s| s.parse().expect("neighbours"));
    let mut s = cavoid::generators::crowd(na, n, nb, 1);
    if let Some(h) = a.get(5) {
        s.simulation.horizon = h.parse().expect("horizon");
    }
    cavoid::atomic::write_atomic(std::path::Path::new(&a[2]), s.to_json_pretty().as_bytes())
        .expect("write");
}
