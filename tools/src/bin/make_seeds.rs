//! Regenerates the committed seed corpora in corpus/<target>/: small deterministic inputs that
//! decode to theorem-mode cases and pass. Run: `cargo run --release -p cavoid-tools --bin make_seeds`.
use cavoid::fuzzing::{corpus::content_hash, decode, targets, Stress, Target};
use cavoid::sensing::PairRng;
use rand::RngCore;

fn save(target: &str, data: &[u8]) {
    let dir = std::path::Path::new("corpus").join(target);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("seed-{}", content_hash(data))), data).unwrap();
}

fn main() {
    for (t, name) in [
        (Target::AdversarialNoise, "adversarial_noise"),
        (Target::AdversarialInit, "adversarial_init"),
    ] {
        let mut kept = 0;
        for k in 0..10_000u64 {
            let mut data = vec![0u8; 1024];
            PairRng::new(11, k, name.len(), 0).fill_bytes(&mut data);
            data[0] = 0; // theorem mode
            match decode(t, &data) {
                Some(c) if c.stress == Stress::None && targets::closed_loop(t, &data).is_ok() => {
                    save(name, &data);
                    kept += 1;
                }
                _ => {}
            }
            if kept == 6 {
                break;
            }
        }
    }
    for k in 0..6u64 {
        let mut data = vec![0u8; 64];
        PairRng::new(12, k, 0, 0).fill_bytes(&mut data);
        assert!(targets::lipschitz(&data).is_ok());
        save("lipschitz", &data);
    }
    let mut kept = 0;
    for k in 0..10_000u64 {
        let mut data = vec![0u8; 1536];
        PairRng::new(13, k, 0, 0).fill_bytes(&mut data);
        data[0] = 0;
        if decode(Target::AdversarialNoise, &data).is_some()
            && targets::lyapunov_rate(&data).is_ok()
        {
            save("lyapunov_rate", &data);
            kept += 1;
        }
        if kept == 4 {
            break;
        }
    }
    for f in [
        "scenarios/paper_example_a.json",
        "scenarios/paper_example_b.json",
    ] {
        save("scenario_json", &std::fs::read(f).unwrap());
    }
    for bad in [&b"{"[..], b"{\"name\": 1}", b"[]", b"{\"dimension\": -1}"] {
        save("scenario_json", bad);
    }
}
