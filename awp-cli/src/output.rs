//! Result files written all or nothing.
//!
//! A [`Staging`] of a folder first checks every target (none may be a
//! folder), then each file is written in full to a temporary beside its
//! target (a large one as it is computed), and [`Staging::commit`] moves
//! them all into place or none: a target that existed is set aside first
//! and put back if any move fails. A failure, a dropped staging, or
//! SIGINT/SIGTERM/SIGHUP (see [`remove_on_signals`]) removes the
//! temporaries; those of an earlier run that was killed outright
//! (SIGKILL, a power cut) are removed by the next commit of the same
//! files into the folder.
//!
//! Every change to the folder is made holding one lock, which the signal
//! handler takes before it undoes anything: a signal during a commit
//! waits for the commit to end (all moved), one before it undoes it all,
//! and nothing is created after the handler has cleaned up.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use crate::app_err;
use crate::error::AppError;

/// The write buffer of a streamed file (B): a 2.8 MB time series in a
/// dozen writes rather than hundreds. Each write also starts the disk on
/// what it wrote ([`start_writeback`]), so the smaller the buffer, the
/// less the sync at the close waits for: the buffer's last contents.
const STREAM_BUFFER: usize = 1 << 18;

/// What an interrupted write leaves behind, registered while it exists so
/// that a signal handler can undo it.
#[derive(Clone, Debug, PartialEq)]
enum Leftover {
    /// A temporary file, to remove.
    Temporary(PathBuf),
    /// An old target set aside during a commit, to put back.
    SetAside { aside: PathBuf, target: PathBuf },
    /// A new file moved onto a target that did not exist, to remove.
    Placed(PathBuf),
    /// A folder created for the results, to remove if still empty.
    CreatedDir(PathBuf),
}

/// Every leftover of the writes in progress in this process. Held while
/// the folder is changed (see the module's doc).
static LEFTOVERS: Mutex<Vec<Leftover>> = Mutex::new(Vec::new());

fn leftovers() -> MutexGuard<'static, Vec<Leftover>> {
    LEFTOVERS.lock().unwrap_or_else(|e| e.into_inner())
}

/// The folders this process has committed results into, so that an
/// interrupt after a commit (while the command prints its tables) says
/// the results are there and whole, rather than only "interrupted".
static COMMITTED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The message of an interrupt: what was undone, or what is in place.
fn interrupted_message(undone: bool, committed: &[PathBuf]) -> String {
    if undone {
        return "awp: interrupted; the files being written were removed, earlier results are as they were".into();
    }
    if committed.is_empty() {
        return "awp: interrupted".into();
    }
    let folders: Vec<String> = committed.iter().map(|d| d.display().to_string()).collect();
    format!(
        "awp: interrupted after its results were written, whole, into {}",
        folders.join(", ")
    )
}

/// Undoes every write in progress: temporaries removed, set-aside targets
/// put back, new files without an old one removed; returns whether there
/// was any. The lock stays held, so nothing is written after.
fn undo_all() -> (MutexGuard<'static, Vec<Leftover>>, bool) {
    let mut all = leftovers();
    let any = !all.is_empty();
    for l in std::mem::take(&mut *all).iter().rev() {
        let _ = undo(l);
    }
    (all, any)
}

/// Undoes the writes in progress whose files `within` accepts.
#[cfg(test)]
fn undo_where(within: impl Fn(&Path) -> bool) {
    let mut all = leftovers();
    let (mine, others): (Vec<Leftover>, Vec<Leftover>) =
        all.drain(..).partition(|l| within(l.path()));
    *all = others;
    for l in mine.iter().rev() {
        let _ = undo(l);
    }
}

#[cfg(test)]
impl Leftover {
    fn path(&self) -> &Path {
        match self {
            Leftover::Temporary(p) | Leftover::Placed(p) | Leftover::CreatedDir(p) => p,
            Leftover::SetAside { target, .. } => target,
        }
    }
}

/// Undoes one leftover; a set-aside file that cannot be put back is an
/// error naming where it is.
fn undo(l: &Leftover) -> Result<(), String> {
    match l {
        Leftover::Temporary(p) | Leftover::Placed(p) => {
            let _ = std::fs::remove_file(p);
        }
        Leftover::SetAside { aside, target } => {
            if let Err(e) = std::fs::rename(aside, target) {
                return Err(format!(
                    "the earlier {} could not be put back ({e}) and is kept as {}",
                    target.display(),
                    aside.display()
                ));
            }
        }
        Leftover::CreatedDir(d) => {
            let _ = std::fs::remove_dir(d);
        }
    }
    Ok(())
}

/// The exit status after SIGINT (128 + 2), as shells report it.
const INTERRUPTED_STATUS: i32 = 130;

/// On SIGINT, SIGTERM or SIGHUP: undo the writes in progress, then exit
/// with status 130. Call once, at the start of the program.
pub fn remove_on_signals() -> Result<(), AppError> {
    ctrlc::set_handler(|| {
        let (_held, any) = undo_all();
        let committed = COMMITTED.lock().unwrap_or_else(|e| e.into_inner());
        eprintln!("{}", interrupted_message(any, &committed));
        std::process::exit(INTERRUPTED_STATUS);
    })
    .map_err(|e| app_err!("cannot install the signal handler: {e}"))
}

/// The temporary name of `name` in a write by process `pid`.
fn temporary_name(name: &str, pid: u32) -> String {
    format!(".{name}.tmp-{pid}")
}

/// The name an old `name` is set aside under during a commit by `pid`.
fn aside_name(name: &str, pid: u32) -> String {
    format!(".{name}.old-{pid}")
}

/// A leftover's name parsed: (target name, pid, set aside?).
fn parse_leftover(file: &str) -> Option<(&str, u32, bool)> {
    let rest = file.strip_prefix('.')?;
    let (stem, pid, aside) = if let Some((stem, pid)) = rest.rsplit_once(".tmp-") {
        (stem, pid, false)
    } else {
        let (stem, pid) = rest.rsplit_once(".old-")?;
        (stem, pid, true)
    };
    Some((stem, pid.parse().ok()?, aside))
}

/// A leftover this old (s) is stale where liveness cannot be checked.
const STALE_AGE_S: u64 = 24 * 3600;

/// Whether the process that wrote `path` is gone: by /proc where there is
/// one, else by the file's age. (A pid in use again keeps its leftover.)
fn writer_is_gone(path: &Path, pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    if Path::new("/proc/self").exists() {
        return !Path::new("/proc").join(pid.to_string()).exists();
    }
    path.metadata()
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|age| age.as_secs() > STALE_AGE_S)
}

/// Removes the leftovers of dead earlier runs in `dir` of the files
/// `names` only (a user's own `.notes.tmp-12` is not awp's): a temporary
/// is removed, a set-aside old file goes back where its target is
/// missing (and is removed where a newer one is in place).
fn remove_stale(dir: &Path, names: &[String]) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some((stem, pid, aside)) = file.to_str().and_then(parse_leftover) else {
            continue;
        };
        let path = entry.path();
        let ours = names.iter().any(|n| n == stem) && path.is_file();
        if !ours || !writer_is_gone(&path, pid) {
            continue;
        }
        let target = dir.join(stem);
        if aside && !target.exists() {
            let _ = std::fs::rename(&path, &target);
        } else {
            let _ = std::fs::remove_file(&path);
        }
    }
}

/// A set of result files being written into one folder.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    /// (temporary, target) of each file staged.
    staged: Vec<(PathBuf, PathBuf)>,
    /// Old files to remove at the commit if they are there (stale figures).
    obsolete: Vec<String>,
    /// The folders it created, outermost first: removed again (if empty)
    /// when nothing is committed.
    created: Vec<PathBuf>,
}

/// A file being written as it is computed, into its temporary.
pub struct StagedFile {
    path: PathBuf,
    out: BufWriter<File>,
}

impl Write for StagedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let before = self.out.buffer().len();
        let n = self.out.write(buf)?;
        if self.out.buffer().len() < before + n {
            // The buffer (or `buf` itself) went to the file.
            start_writeback(self.out.get_ref());
        }
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Starts the disk writing what is in the file so far, without waiting
/// for it: the file is synced at its close (all-or-nothing: it must be on
/// the disk before it replaces the earlier one), and a time series
/// written out while it was computed leaves that sync only its tail to
/// wait for (the reference curb's 2.8 MB: 6.5 ms of sync at the close
/// before). Advice only: an error here is the sync's to report.
#[cfg(target_os = "linux")]
fn start_writeback(file: &File) {
    use std::os::fd::AsRawFd;
    // SAFETY: `file` is open for the whole call, which only schedules
    // the writing of its pages (offset 0, length 0: the whole file).
    unsafe {
        libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
    }
}

/// Elsewhere the sync at the close writes the whole file.
#[cfg(not(target_os = "linux"))]
fn start_writeback(_: &File) {}

/// What a commit did: the files written, the earlier ones removed, and
/// the earlier ones that could not be removed (with why).
#[derive(Debug, Default)]
pub struct Committed {
    pub written: Vec<PathBuf>,
    pub removed: Vec<PathBuf>,
    pub not_removed: Vec<(PathBuf, String)>,
}

impl Staging {
    /// Prepares writing the files `names` into `dir`: refuses a `dir` that
    /// is a file, creates it, and refuses a target that is a folder —
    /// before anything is written.
    pub fn new(dir: &Path, names: &[String]) -> Result<Staging, AppError> {
        if dir.symlink_metadata().is_ok() && !dir.is_dir() {
            return Err(app_err!(
                "cannot write into {}: it is not a folder (a file, or a link to nothing); nothing was written",
                dir.display()
            ));
        }
        let created = create_dirs(dir)
            .map_err(|e| app_err!("cannot create the output directory {}: {e}", dir.display()))?;
        let staging = Staging {
            dir: dir.to_path_buf(),
            staged: Vec::new(),
            obsolete: Vec::new(),
            created,
        };
        for name in names {
            let target = dir.join(name);
            if target.is_dir() {
                return Err(app_err!(
                    "cannot write {}: a directory is in the way; nothing was written",
                    target.display()
                ));
            }
        }
        staging.probe()?;
        Ok(staging)
    }

    /// That files can be created in the folder, before any work (a sweep
    /// into a read-only folder would otherwise run every case first).
    fn probe(&self) -> Result<(), AppError> {
        let probe = self.dir.join(temporary_name("probe", std::process::id()));
        match File::create(&probe) {
            Ok(_) => {
                let _ = std::fs::remove_file(&probe);
                Ok(())
            }
            Err(e) => Err(app_err!(
                "cannot write into {}: {e}; nothing was written",
                self.dir.display()
            )),
        }
    }

    /// A new temporary for `name`, registered and created under the lock.
    fn temporary(&mut self, name: &str) -> Result<(PathBuf, File), AppError> {
        let target = self.dir.join(name);
        let tmp = self.dir.join(temporary_name(name, std::process::id()));
        let mut held = leftovers();
        held.push(Leftover::Temporary(tmp.clone()));
        self.staged.push((tmp.clone(), target.clone()));
        let file = File::create(&tmp).map_err(|e| write_error(&target, &e))?;
        drop(held);
        Ok((tmp, file))
    }

    /// A file to write `name` into as its contents are computed (through a
    /// buffer of [`STREAM_BUFFER`] bytes); finish
    /// it with [`Staging::close`].
    pub fn create(&mut self, name: &str) -> Result<StagedFile, AppError> {
        let (path, file) = self.temporary(name)?;
        Ok(StagedFile {
            path,
            out: BufWriter::with_capacity(STREAM_BUFFER, file),
        })
    }

    /// Flushes a file from [`Staging::create`] to disk.
    pub fn close(&self, file: StagedFile) -> Result<(), AppError> {
        let target = self.target_of(&file.path);
        let f = file
            .out
            .into_inner()
            .map_err(|e| write_error(&target, e.error()))?;
        f.sync_all().map_err(|e| write_error(&target, &e))
    }

    /// Stages `name` with these contents.
    pub fn write(&mut self, name: &str, contents: &[u8]) -> Result<(), AppError> {
        let (_, mut f) = self.temporary(name)?;
        let target = self.dir.join(name);
        f.write_all(contents)
            .and_then(|()| f.sync_all())
            .map_err(|e| write_error(&target, &e))
    }

    /// Removes the file `name`, if there is one, at the commit (a result
    /// of an earlier run that this one does not replace).
    pub fn remove(&mut self, name: &str) {
        self.obsolete.push(name.to_string());
    }

    fn target_of(&self, tmp: &Path) -> PathBuf {
        self.staged
            .iter()
            .find(|(t, _)| t == tmp)
            .map(|(_, target)| target.clone())
            .unwrap_or_else(|| tmp.to_path_buf())
    }

    /// The names this staging writes or removes.
    fn names(&self) -> Vec<String> {
        let written = self.staged.iter().filter_map(|(_, t)| t.file_name());
        let mut names: Vec<String> = written.map(|n| n.to_string_lossy().to_string()).collect();
        names.extend(self.obsolete.iter().cloned());
        names
    }

    /// Moves every staged file into place, or none: a target that exists
    /// is set aside first and put back if a move fails. Then removes the
    /// obsolete files and the leftovers of killed earlier runs of these
    /// files. All under the lock: a signal waits until it is done.
    pub fn commit(mut self) -> Result<Committed, AppError> {
        let mut held = leftovers();
        remove_stale(&self.dir, &self.names());
        let staged = std::mem::take(&mut self.staged);
        let mut done: Vec<Leftover> = Vec::new();
        let pid = std::process::id();
        for (tmp, target) in &staged {
            if let Err(e) = place(tmp, target, pid, &mut done, &mut held) {
                let failures: Vec<String> =
                    done.iter().rev().filter_map(|l| undo(l).err()).collect();
                held.retain(|x| !done.contains(x));
                self.staged = staged.clone();
                drop(held);
                return Err(commit_error(target, &e, &failures));
            }
        }
        held.retain(|x| !done.contains(x));
        for l in &done {
            if let Leftover::SetAside { aside, .. } = l {
                let _ = std::fs::remove_file(aside);
            }
        }
        held.retain(|x| {
            !staged
                .iter()
                .any(|(tmp, _)| *x == Leftover::Temporary(tmp.clone()))
        });
        held.retain(|x| {
            !self
                .created
                .iter()
                .any(|d| *x == Leftover::CreatedDir(d.clone()))
        });
        self.created.clear();
        // Recorded under the lock, so an interrupt after it knows.
        let mut folders = COMMITTED.lock().unwrap_or_else(|e| e.into_inner());
        if !folders.contains(&self.dir) {
            folders.push(self.dir.clone());
        }
        drop(folders);
        let mut committed = Committed {
            written: staged.into_iter().map(|(_, t)| t).collect(),
            ..Committed::default()
        };
        for name in std::mem::take(&mut self.obsolete) {
            let path = self.dir.join(name);
            if !path.is_file() {
                continue;
            }
            match std::fs::remove_file(&path) {
                Ok(()) => committed.removed.push(path),
                Err(e) => committed.not_removed.push((path, e.to_string())),
            }
        }
        Ok(committed)
    }
}

/// A failed commit's message: the move that failed and, if putting the
/// earlier files back failed too, where they are.
fn commit_error(target: &Path, e: &std::io::Error, failures: &[String]) -> AppError {
    if failures.is_empty() {
        return write_error(target, e);
    }
    app_err!(
        "cannot write {}: {e}; putting the earlier files back failed too: {}",
        target.display(),
        failures.join("; ")
    )
}

/// Creates `dir` and its missing parents; returns those it created,
/// outermost first, each registered for removal.
fn create_dirs(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_path_buf)
        .collect();
    missing.reverse();
    let mut held = leftovers();
    held.extend(missing.iter().cloned().map(Leftover::CreatedDir));
    if let Err(e) = std::fs::create_dir_all(dir) {
        for d in missing.iter().rev() {
            let l = Leftover::CreatedDir(d.clone());
            let _ = undo(&l);
            held.retain(|x| *x != l);
        }
        return Err(e);
    }
    Ok(missing)
}

/// Moves `tmp` onto `target`, setting an existing target aside first;
/// records (and registers, in `held`) what it did in `done`.
fn place(
    tmp: &Path,
    target: &Path,
    pid: u32,
    done: &mut Vec<Leftover>,
    held: &mut Vec<Leftover>,
) -> std::io::Result<()> {
    if target.exists() {
        let name = target.file_name().unwrap_or_default().to_string_lossy();
        let aside = target.with_file_name(aside_name(&name, pid));
        std::fs::rename(target, &aside)?;
        let l = Leftover::SetAside {
            aside,
            target: target.to_path_buf(),
        };
        held.push(l.clone());
        done.push(l);
    } else {
        let l = Leftover::Placed(target.to_path_buf());
        held.push(l.clone());
        done.push(l);
    }
    std::fs::rename(tmp, target)
}

impl Drop for Staging {
    /// An uncommitted staging removes its temporaries and the folders it
    /// created (if empty).
    fn drop(&mut self) {
        let mut held = leftovers();
        for (tmp, _) in &self.staged {
            let l = Leftover::Temporary(tmp.clone());
            let _ = undo(&l);
            held.retain(|x| *x != l);
        }
        for d in self.created.iter().rev() {
            let l = Leftover::CreatedDir(d.clone());
            let _ = undo(&l);
            held.retain(|x| *x != l);
        }
    }
}

/// Refuses to write or remove `names` in `dir` where one is an input the
/// command read (`inputs`): a scenario named `summary.json`, a road file
/// `timeseries.csv`, a sweep file in its own output folder. Paths are
/// compared canonical (`./a/../a`, links); inputs that no longer exist
/// cannot be replaced.
pub fn refuse_inputs(dir: &Path, names: &[String], inputs: &[PathBuf]) -> Result<(), AppError> {
    let inputs: Vec<PathBuf> = inputs
        .iter()
        .filter_map(|p| std::fs::canonicalize(p).ok())
        .collect();
    for name in names {
        let target = dir.join(name);
        if let Ok(t) = std::fs::canonicalize(&target) {
            if inputs.contains(&t) {
                return Err(app_err!(
                    "{} is one of the inputs: writing the results there would replace it; choose another --out",
                    target.display()
                ));
            }
        }
    }
    Ok(())
}

fn write_error(target: &Path, e: &std::io::Error) -> AppError {
    app_err!(
        "cannot write {}: {e}; no result file was written",
        target.display()
    )
}

/// Writes `files` (name, contents) into `dir`, all or nothing; returns
/// The names of the files in `dir` that `keep` accepts (none if `dir`
/// cannot be read): an earlier run's figures, found to be replaced.
pub fn file_names_in(dir: &Path, keep: impl Fn(&str) -> bool) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| keep(n))
        .collect()
}

/// the paths written.
pub fn write_all(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, AppError> {
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    let mut staging = Staging::new(dir, &names)?;
    for (name, contents) in files {
        staging.write(name, contents)?;
    }
    Ok(staging.commit()?.written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_interrupt_says_what_is_on_disk() {
        let committed = [PathBuf::from("results/a"), PathBuf::from("results/b")];
        assert_eq!(
            interrupted_message(true, &committed),
            "awp: interrupted; the files being written were removed, earlier results are as they were"
        );
        assert_eq!(interrupted_message(false, &[]), "awp: interrupted");
        assert_eq!(
            interrupted_message(false, &committed),
            "awp: interrupted after its results were written, whole, into results/a, results/b"
        );
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("awp-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn names_in(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    }

    fn files() -> Vec<(String, Vec<u8>)> {
        vec![
            ("out.csv".to_string(), b"a,b\n".to_vec()),
            ("out.json".to_string(), b"{}".to_vec()),
        ]
    }

    #[test]
    fn writes_every_file_or_none() {
        let dir = scratch("all");
        let written = write_all(&dir, &files()).unwrap();
        assert_eq!(written, [dir.join("out.csv"), dir.join("out.json")]);
        assert_eq!(std::fs::read(dir.join("out.csv")).unwrap(), b"a,b\n");
        // A file where the directory should be.
        let blocker = dir.join("blocker");
        std::fs::write(&blocker, "a file").unwrap();
        let e = write_all(&blocker.join("sub"), &files()).unwrap_err();
        assert!(e.0.starts_with("cannot create the output directory"), "{e}");
        // A directory where a target should be: refused before anything
        // is written, the old files untouched.
        std::fs::remove_file(dir.join("out.json")).unwrap();
        std::fs::create_dir(dir.join("out.json")).unwrap();
        let new = vec![
            ("out.csv".to_string(), b"new\n".to_vec()),
            files()[1].clone(),
        ];
        let e = write_all(&dir, &new).unwrap_err();
        assert!(e.0.contains("out.json: a directory is in the way"), "{e}");
        assert_eq!(std::fs::read(dir.join("out.csv")).unwrap(), b"a,b\n");
        assert_eq!(names_in(&dir), ["blocker", "out.csv", "out.json"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_failed_move_puts_the_old_files_back() {
        let dir = scratch("rollback");
        write_all(&dir, &files()).unwrap();
        let mut s = Staging::new(&dir, &["out.csv".into(), "out.json".into()]).unwrap();
        s.write("out.csv", b"new\n").unwrap();
        s.write("out.json", b"[]").unwrap();
        // The second temporary vanishes before the commit: its move fails.
        std::fs::remove_file(dir.join(temporary_name("out.json", std::process::id()))).unwrap();
        assert!(s.commit().is_err());
        assert_eq!(std::fs::read(dir.join("out.csv")).unwrap(), b"a,b\n");
        assert_eq!(std::fs::read(dir.join("out.json")).unwrap(), b"{}");
        assert_eq!(names_in(&dir), ["out.csv", "out.json"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_dropped_or_interrupted_write_leaves_nothing() {
        let dir = scratch("drop");
        {
            let mut s = Staging::new(&dir, &["big.csv".into()]).unwrap();
            let mut f = s.create("big.csv").unwrap();
            f.write_all(b"t\n0\n").unwrap();
            s.close(f).unwrap();
        }
        // The folder it created is gone again, with its parent.
        assert!(!dir.exists());
        {
            let _s = Staging::new(&dir.join("a/b"), &[]).unwrap();
            assert!(dir.join("a/b").is_dir());
        }
        assert!(!dir.exists());
        std::fs::create_dir_all(&dir).unwrap();
        // What the signal handler does, mid-write.
        let mut s = Staging::new(&dir, &["big.csv".into()]).unwrap();
        s.write("big.csv", b"t\n").unwrap();
        undo_where(|p| p.starts_with(&dir));
        assert!(names_in(&dir).is_empty());
        std::mem::forget(s);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn stale_temporaries_of_dead_runs_are_removed() {
        let dir = scratch("stale");
        std::fs::create_dir_all(&dir).unwrap();
        // No process has pid u32::MAX - 1 (Linux pids stay below 2^22).
        let dead = u32::MAX - 1;
        std::fs::write(dir.join(temporary_name("out.csv", dead)), "t\n").unwrap();
        // A commit killed after setting the old out.json aside.
        std::fs::write(dir.join(aside_name("out.json", dead)), "{}").unwrap();
        // Not awp's: a user's files that only look like leftovers, and a
        // live process's temporary.
        std::fs::write(dir.join(temporary_name("notes", dead)), "mine").unwrap();
        std::fs::create_dir(dir.join(aside_name("out.csv", dead))).unwrap();
        let mine = temporary_name("x.csv", std::process::id());
        std::fs::write(dir.join(&mine), "").unwrap();
        std::fs::write(dir.join(".hidden.tmp-notapid"), "").unwrap();
        write_all(&dir, &files()).unwrap();
        // The dead run's leftovers of out.csv and out.json are gone (the
        // set-aside out.json removed, a newer one being in place); the
        // rest is kept.
        let mut kept = vec![
            ".hidden.tmp-notapid".to_string(),
            aside_name("out.csv", dead),
            temporary_name("notes", dead),
            mine.clone(),
            "out.csv".into(),
            "out.json".into(),
        ];
        kept.sort();
        assert_eq!(names_in(&dir), kept);
        assert_eq!(std::fs::read(dir.join("out.json")).unwrap(), b"{}");
        assert_eq!(parse_leftover(".a.b.tmp-12"), Some(("a.b", 12, false)));
        assert_eq!(parse_leftover(".a.old-7"), Some(("a", 7, true)));
        assert_eq!(parse_leftover("a.tmp-7"), None);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn obsolete_files_are_removed_at_the_commit() {
        let dir = scratch("obsolete");
        write_all(&dir, &[("old.png".to_string(), b"png".to_vec())]).unwrap();
        let mut s = Staging::new(&dir, &["out.csv".into()]).unwrap();
        s.write("out.csv", b"t\n").unwrap();
        s.remove("old.png");
        s.remove("never-there.png");
        let done = s.commit().unwrap();
        assert_eq!(done.written, [dir.join("out.csv")]);
        assert_eq!(done.removed, [dir.join("old.png")]);
        assert!(done.not_removed.is_empty());
        assert_eq!(names_in(&dir), ["out.csv"]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
