//! The pair-force rings (`wetjam::neighbor::Ring`) of saved states, per number of workers:
//! `cargo run --release --example ring_sizes -- STATE... [--wet]`.
use wetjam::ContactParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let wet = args.iter().any(|a| a == "--wet");
    println!("state,wet,particles,entries,workers,ring_slots,far,buffer_per_entry");
    for path in args.iter().filter(|a| !a.starts_with("--")) {
        let mut sys = wetjam::io::state_file::load(std::path::Path::new(path), 0.1)?.system;
        if wet {
            sys.set_params(ContactParams {
                gamma_s: 3e-3,
                ..Default::default()
            })?;
        } else {
            sys.set_params(ContactParams::default())?;
        }
        sys.ensure_neighbors()?;
        let m = sys.nlist.entries();
        for workers in 1..=4 {
            match sys.nlist.ring(workers) {
                Some(r) => println!(
                    "{path},{wet},{},{m},{workers},{},{},{:.3}",
                    sys.n(),
                    r.ring_len(),
                    r.far(),
                    r.buffer_len() as f64 / m as f64
                ),
                None => println!("{path},{wet},{},{m},{workers},none,,", sys.n()),
            }
        }
    }
    Ok(())
}
