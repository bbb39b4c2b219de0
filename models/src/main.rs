//! `awp`: the command line of the awp toolkit.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use models::registry;

/// Dynamic loads on aerial work platforms: models, equations, simulations.
#[derive(Parser)]
#[command(name = "awp", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the compiled-in models: coordinates, bodies, markers, parameters.
    Models,
    /// Print the derived equations of motion of a model.
    Equations {
        /// Model name, e.g. medium_awp.
        model: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

#[derive(Copy, Clone, ValueEnum)]
enum Format {
    Text,
    Latex,
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Models => {
            for m in registry::all() {
                println!("{}", m.name);
                for line in m.description.lines() {
                    println!("    {line}");
                }
                println!("  coordinates: {}", m.coordinates.join(", "));
                println!("  bodies:      {}", m.bodies.join(", "));
                println!("  joints:      {}", m.joints.join(", "));
                println!("  markers:     {}", m.markers.join(", "));
                println!("  parameters:  {}", m.parameters.join(", "));
            }
        }
        Command::Equations { model, format } => {
            let m = registry::find(&model).map_err(anyhow::Error::msg)?;
            match format {
                Format::Text => {
                    print!("{}", m.equations_text);
                    println!("\nOperation counts of the generated functions:");
                    for o in m.op_counts {
                        println!(
                            "  {:36} {:5} ops ({} add, {} mul, {} div, {} trig)",
                            o.function,
                            o.total(),
                            o.add,
                            o.mul,
                            o.div,
                            o.trig
                        );
                    }
                }
                Format::Latex => print!("{}", m.equations_latex),
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
