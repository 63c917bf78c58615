use clap::Parser;

mod cli;

#[derive(Parser)]
#[command(
    name = "wetjam",
    version,
    about = "Jammed wet granular matter: compression and oscillatory shear of frictionless spheres with capillary bridges"
)]
struct Cli {
    #[command(subcommand)]
    command: cli::Command,
    /// Worker threads (default: all cores).
    #[arg(long, global = true)]
    threads: Option<usize>,
}

fn main() {
    let cli = Cli::parse();
    // The command runs inside the pool, on one of its threads: a parallel loop then starts
    // on the thread that reaches it (on one thread, inline), instead of being handed from
    // the main thread to a worker and back, which cost a context switch each time (4 per
    // FIRE iteration, 6 per velocity-Verlet step; validation/PERFORMANCE.md).
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = cli.threads {
        pool = pool.num_threads(t);
    }
    let pool = match pool.build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start the worker threads: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = pool.install(|| cli::run(cli.command).map_err(|e| e.to_string())) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
