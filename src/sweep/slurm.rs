//! `sacpid sweep PLAN --emit slurm`: an `sbatch` array script, one array task per sweep
//! task, each running `sacpid sweep PLAN --task $SLURM_ARRAY_TASK_ID` (the same code path as
//! a local sweep: skip what is done, resume an interrupted run), and a collect script that
//! writes the report once the array has finished.

use super::plan::Plan;
use super::run::{Status, eval_args, status, train_args};
use std::path::Path;

fn quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-=:,+".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The array script. `exe`, `plan_file` and `workdir` should be absolute (the tasks run on
/// other nodes, in `workdir`).
pub fn array_script(plan: &Plan, exe: &Path, plan_file: &Path, workdir: &Path) -> String {
    let n = plan.points.len();
    let sl = &plan.slurm;
    let logs = workdir.join(&plan.out).join("logs");
    let mut t = String::from("#!/bin/bash\n");
    t += &format!("#SBATCH --job-name=sacpid-{}\n", plan.name);
    t += &format!("#SBATCH --array=0-{}\n", n.saturating_sub(1));
    t += &format!("#SBATCH --cpus-per-task={}\n", sl.cpus_per_task);
    t += &format!("#SBATCH --time={}\n", sl.time);
    t += &format!("#SBATCH --mem={}\n", sl.mem);
    t += &format!("#SBATCH --output={}/task-%a.out\n", logs.display());
    if !sl.partition.is_empty() {
        t += &format!("#SBATCH --partition={}\n", sl.partition);
    }
    t += &format!(
        "# Sweep {} from {}: {n} tasks. Submit: jid=$(sbatch --parsable THIS); then\n\
         # sbatch --dependency=afterany:$jid the collect script.\n\
         # Each task runs, in {}, the commands below (skipping what is done;\n\
         # an interrupted training resumes from its checkpoint):\n",
        plan.name,
        plan.file.display(),
        workdir.display()
    );
    for (i, p) in plan.points.iter().enumerate() {
        let train = match p.baseline {
            Some(_) => String::new(),
            None => format!(
                "sacpid {}; ",
                train_args(plan, p, Status::Fresh)
                    .iter()
                    .map(|a| quote(a))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
        };
        let eval: Vec<String> = eval_args(plan, p).iter().map(|a| quote(a)).collect();
        t += &format!("#   {i}: {}: {train}sacpid {}\n", p.name, eval.join(" "));
    }
    t += "set -euo pipefail\n";
    t += &format!("mkdir -p {}\n", quote(&logs.display().to_string()));
    t += &format!("cd {}\n", quote(&workdir.display().to_string()));
    t += &format!(
        "exec {} sweep {} --out {} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        quote(&exe.display().to_string()),
        quote(&plan_file.display().to_string()),
        quote(&workdir.join(&plan.out).display().to_string())
    );
    t
}

/// The collect script: `sacpid sweep report` on the sweep's folder.
pub fn collect_script(plan: &Plan, exe: &Path, workdir: &Path) -> String {
    let out = workdir.join(&plan.out);
    format!(
        "#!/bin/bash\n#SBATCH --job-name=sacpid-{}-report\n#SBATCH --cpus-per-task=1\n\
         #SBATCH --time=00:30:00\n#SBATCH --output={}/report.out\nset -euo pipefail\ncd {}\n\
         exec {} sweep report {} -o {}\n",
        plan.name,
        out.join("logs").display(),
        quote(&workdir.display().to_string()),
        quote(&exe.display().to_string()),
        quote(&out.display().to_string()),
        quote(&out.join("report.md").display().to_string()),
    )
}

/// How many tasks are done, for the dry run's summary.
pub fn done_count(plan: &Plan) -> usize {
    plan.points
        .iter()
        .filter(|p| status(plan, p) == Status::Done)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_array_has_one_task_per_point_and_runs_the_task_command() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("plan.toml");
        std::fs::write(
            &f,
            "name = \"t\"\npaths = \"path1\"\nseeds = [1, 2]\nconfig = \"configs/fast.toml\"\n\
             [grid]\n\"sac.anchor_weight\" = [10.0, 30.0]\n[slurm]\ntime = \"00:20:00\"\n",
        )
        .unwrap();
        let plan = Plan::load(&f).unwrap();
        let s = array_script(&plan, Path::new("/opt/sacpid"), &f, Path::new("/w"));
        assert!(s.contains("#SBATCH --array=0-3\n"));
        assert!(s.contains("#SBATCH --time=00:20:00\n"));
        assert!(s.contains("--task \"$SLURM_ARRAY_TASK_ID\""));
        assert!(s.contains("--set sac.anchor_weight=30.0 --seed 2"));
        assert!(s.contains("#SBATCH --output=/w/sweeps/t/logs/task-%a.out"));
        assert!(
            collect_script(&plan, Path::new("/opt/sacpid"), Path::new("/w"))
                .contains("sweep report /w/sweeps/t -o /w/sweeps/t/report.md")
        );
    }
}
