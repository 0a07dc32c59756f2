//! `station model-report`: its command line and what it prints.

use super::output::{self, Format};
use super::{default_seeds, figures, measure, Report};
use crate::exit::Exit;
use crate::{errln, outln};

/// `station model-report --help`: what the report measures, how seeds map to campaigns, and
/// what a result means.
pub const LONG_ABOUT: &str = "\
Every thesis figure of docs/model.md's table, measured over independent seeds.

Runs each figure's conditions as campaigns through the firmware in process (as `station run`
does) and measures the figure on the firmware's records, or, where a campaign cannot express the
conditions or the station does not measure the quantity, on the rig's truth (the `on` column says
which). Prints per figure the thesis value, the mean +- standard deviation and the range over the
seeds, the tolerance, the bound on the standard deviation and the result: a figure passes when its
mean is within the tolerance and its standard deviation within the bound.

Seed s runs campaign k of a figure with the seed `station sweep` gives grid point k of base seed s
(SplitMix64), so each seed drives whole campaigns and no two seeds share one; the same seeds give
the same report for any --jobs. Exit code 0 when the report is printed, whatever the figures'
results (its last line counts them). See docs/model.md, \"Reproducing the figures\".";

/// `station model-report`'s options.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelReportArgs {
    /// Seeds 1 to N (2 to 1000).
    #[arg(long, value_name = "N", default_value_t = 8,
          value_parser = clap::value_parser!(u64).range(2..=1000), conflicts_with = "seed_list")]
    pub seeds: u64,
    /// These seeds instead (comma-separated, each 0 to 2^63-1, at least two, all different).
    #[arg(long, value_name = "A,B,..", value_delimiter = ',',
          value_parser = clap::value_parser!(u64).range(0..=i64::MAX as u64))]
    pub seed_list: Option<Vec<u64>>,
    /// Worker threads [default: one per core].
    #[arg(long, short, value_name = "J", value_parser = clap::value_parser!(u16).range(1..=256))]
    pub jobs: Option<u16>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Only these figures (comma-separated): a figure's name (`table53.t_m`) or its group, the
    /// part before the dot (`table53`). `--only list` lists the names.
    #[arg(long, value_name = "NAME", value_delimiter = ',')]
    pub only: Option<Vec<String>>,
}

/// The seeds `args` ask for, or why they cannot be used.
pub fn seeds_of(args: &ModelReportArgs) -> Result<Vec<u64>, String> {
    let Some(list) = &args.seed_list else {
        return Ok(default_seeds(args.seeds));
    };
    if list.len() < 2 {
        return Err("--seed-list needs at least two seeds (a spread needs two)".into());
    }
    for (i, s) in list.iter().enumerate() {
        if list[..i].contains(s) {
            return Err(format!(
                "--seed-list names seed {s} twice (the seeds must be independent)"
            ));
        }
    }
    Ok(list.clone())
}

/// The figures `only` selects (all without it), or why a name matches none.
pub fn select(only: Option<&[String]>) -> Result<Vec<&'static figures::Figure>, String> {
    let all = figures::all();
    let Some(names) = only else { return Ok(all) };
    let mut chosen: Vec<&'static figures::Figure> = Vec::new();
    for name in names {
        let group = |f: &figures::Figure| f.name.split('.').next() == Some(name.as_str());
        let hits: Vec<_> = all
            .iter()
            .filter(|f| f.name == name || group(f))
            .copied()
            .collect();
        if hits.is_empty() {
            return Err(format!(
                "--only: no figure or group `{name}` (`--only list` lists them)"
            ));
        }
        for f in hits {
            if !chosen.iter().any(|c| std::ptr::eq(*c, f)) {
                chosen.push(f);
            }
        }
    }
    Ok(chosen)
}

/// Runs `station model-report`.
pub fn model_report_command(args: &ModelReportArgs) -> Exit {
    if args.only.as_deref() == Some(&["list".to_string()][..]) {
        for f in figures::all() {
            outln!("{:<30} {}", f.name, f.label);
        }
        return Exit::Completed;
    }
    let (seeds, chosen) = match seeds_of(args).and_then(|s| Ok((s, select(args.only.as_deref())?)))
    {
        Ok(x) => x,
        Err(e) => {
            errln!("error: {e}");
            return Exit::BadInput;
        }
    };
    let report = match measure(&chosen, &seeds, args.jobs.map(usize::from)) {
        Ok(r) => r,
        Err(e) => {
            errln!("error: {e}");
            return Exit::Io;
        }
    };
    print(&report, args.format)
}

fn print(report: &Report, format: Format) -> Exit {
    let text = match format {
        Format::Text => Ok(output::text(report)),
        Format::Csv => output::csv(report),
        Format::Json => output::json(report).map(|j| j + "\n"),
    };
    match text {
        Ok(t) => {
            crate::outln!("{}", t.trim_end());
            Exit::Completed
        }
        Err(e) => {
            errln!("error: writing the report: {e}");
            Exit::Io
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(seed_list: Option<Vec<u64>>) -> ModelReportArgs {
        ModelReportArgs {
            seeds: 8,
            seed_list,
            jobs: None,
            format: Format::Text,
            only: None,
        }
    }

    #[test]
    fn seeds_default_to_1_to_8_and_a_list_must_be_independent() {
        assert_eq!(seeds_of(&args(None)).unwrap(), (1..=8).collect::<Vec<_>>());
        assert_eq!(seeds_of(&args(Some(vec![7, 3]))).unwrap(), vec![7, 3]);
        assert!(seeds_of(&args(Some(vec![7])))
            .unwrap_err()
            .contains("at least two"));
        assert!(seeds_of(&args(Some(vec![7, 3, 7])))
            .unwrap_err()
            .contains("seed 7 twice"));
    }

    #[test]
    fn only_selects_by_name_or_group_and_names_an_unknown_one() {
        let one = select(Some(&["table53.t_m".to_string()])).unwrap();
        assert_eq!(one.len(), 1);
        let group = select(Some(&["table53".to_string(), "table53.t_m".to_string()])).unwrap();
        assert_eq!(group.len(), 6);
        let e = select(Some(&["table5".to_string()])).unwrap_err();
        assert!(e.contains("`table5`"), "{e}");
        let names: Vec<&str> = figures::all().iter().map(|f| f.name).collect();
        for (i, n) in names.iter().enumerate() {
            assert!(!names[..i].contains(n), "{n} twice");
        }
    }
}
