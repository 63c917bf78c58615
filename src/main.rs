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
    if let Some(t) = cli.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
        {
            eprintln!("error: cannot start {t} threads: {e}");
            std::process::exit(2);
        }
    }
    if let Err(e) = cli::run(cli.command) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
