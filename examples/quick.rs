fn main() {
    let path = std::env::args().nth(1).unwrap();
    let text = std::fs::read_to_string(path).unwrap();
    let (_, mut sys) = cavoid::scenario::Scenario::load(&text).unwrap();
    if std::env::args().nth(2).as_deref() == Some("c") { sys.mode = cavoid::scenario::Mode::Continuous; }
    let s = cavoid::sim::simulate(&sys).unwrap();
    let mut s2 = s.clone(); s2.pairs = None;
    println!("{}", serde_json::to_string_pretty(&s2).unwrap());
    for p in s.pairs.unwrap() { println!("{:?}", p); }
    for c in cavoid::design::numeric_checks(&sys) { println!("{} {} {:.6} {}", c.id, c.holds, c.margin, c.claim); }
}
#[allow(dead_code)]
fn checks() {}
