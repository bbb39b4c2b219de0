//! A row sink that does its work on a thread of its own: the rows are
//! handed over in blocks, so that a slow sink (CSV text: turning every
//! number into its shortest digits) runs beside the integration instead
//! of after each block of it.
//!
//! A write error of the inner sink stops its thread at the first row that
//! failed; the run learns of it at its next row or step, and the error
//! names the time of the row that failed.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

use crate::results::RowSink;

/// Rows handed to the thread at a time.
const BLOCK_ROWS: usize = 256;
/// Blocks that may wait for the thread before a new one blocks the run:
/// bounds the memory when the sink is slower than the run.
const QUEUED_BLOCKS: usize = 8;

/// What the run hands over.
enum Message {
    Begin(Vec<String>),
    /// Rows of `width` values each, one after the other.
    Rows {
        values: Vec<f64>,
        width: usize,
    },
}

/// `S` run on a thread of its own. [`BackgroundSink::finish`] waits for
/// every row to be written and gives `S` back.
pub struct BackgroundSink<S: RowSink + Send + 'static> {
    block: Vec<f64>,
    width: usize,
    to_thread: Option<SyncSender<Message>>,
    thread: Option<JoinHandle<io::Result<S>>>,
    /// Set by the thread when the inner sink failed.
    failed: Arc<AtomicBool>,
}

impl<S: RowSink + Send + 'static> BackgroundSink<S> {
    /// Starts the thread that feeds `inner`.
    pub fn new(inner: S) -> io::Result<Self> {
        let (to_thread, from_run) = sync_channel::<Message>(QUEUED_BLOCKS);
        let failed = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&failed);
        let thread = std::thread::Builder::new()
            .name("awp-writer".into())
            .spawn(move || {
                let mut inner = inner;
                for message in from_run {
                    if let Err(e) = feed(&mut inner, message) {
                        flag.store(true, Ordering::Release);
                        return Err(e);
                    }
                }
                Ok(inner)
            })?;
        Ok(BackgroundSink {
            block: Vec::new(),
            width: 0,
            to_thread: Some(to_thread),
            thread: Some(thread),
            failed,
        })
    }

    /// Hands every row over, waits until the thread has written them, and
    /// gives the inner sink back, or its first error.
    pub fn finish(mut self) -> io::Result<S> {
        self.send_block()?;
        self.to_thread = None;
        self.join()
    }

    /// The thread's result: the inner sink, or the error that stopped it.
    fn join(&mut self) -> io::Result<S> {
        self.to_thread = None;
        let thread = self.thread.take().ok_or_else(stopped)?;
        thread
            .join()
            .unwrap_or_else(|_| Err(io::Error::other("the rows' writer thread panicked")))
    }

    /// The error that stopped the thread, once it stopped.
    fn failure(&mut self) -> io::Error {
        match self.join() {
            Err(e) => e,
            Ok(_) => stopped(),
        }
    }

    fn send(&mut self, message: Message) -> io::Result<()> {
        let sent = self.to_thread.as_ref().map(|tx| tx.send(message));
        match sent {
            Some(Ok(())) => Ok(()),
            _ => Err(self.failure()),
        }
    }

    fn send_block(&mut self) -> io::Result<()> {
        if self.block.is_empty() {
            return Ok(());
        }
        let capacity = self.block.len();
        let values = std::mem::replace(&mut self.block, Vec::with_capacity(capacity));
        let width = self.width;
        self.send(Message::Rows { values, width })
    }

    fn check(&mut self) -> io::Result<()> {
        if self.failed.load(Ordering::Acquire) {
            return Err(self.failure());
        }
        Ok(())
    }
}

/// The error of a sink whose thread is gone without one.
fn stopped() -> io::Error {
    io::Error::other("the rows' writer thread has stopped")
}

/// One message into the inner sink; a row's error names its time.
fn feed<S: RowSink>(inner: &mut S, message: Message) -> io::Result<()> {
    match message {
        Message::Begin(channels) => inner.begin(&channels),
        Message::Rows { values, width } => {
            for row in values.chunks(width.max(1)) {
                inner.row(row).map_err(|e| {
                    io::Error::new(e.kind(), format!("the row at t = {} s: {e}", row[0]))
                })?;
            }
            Ok(())
        }
    }
}

impl<S: RowSink + Send + 'static> RowSink for BackgroundSink<S> {
    fn begin(&mut self, channels: &[String]) -> io::Result<()> {
        self.send_block()?;
        self.send(Message::Begin(channels.to_vec()))
    }

    fn row(&mut self, row: &[f64]) -> io::Result<()> {
        if row.len() != self.width {
            // Rows of another width: the block so far goes as it is.
            self.send_block()?;
            self.width = row.len();
        }
        self.block.extend_from_slice(row);
        if self.block.len() >= BLOCK_ROWS * self.width.max(1) {
            self.check()?;
            self.send_block()?;
        }
        Ok(())
    }

    fn keep_going(&mut self) -> io::Result<()> {
        self.check()
    }
}

impl<S: RowSink + Send + 'static> Drop for BackgroundSink<S> {
    /// A sink dropped unfinished (a run that failed) still stops its
    /// thread before it goes.
    fn drop(&mut self) {
        self.to_thread = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::{CsvRows, TimeSeries};

    /// A sink that fails at its `fail_at`-th row.
    struct Failing {
        rows: usize,
        fail_at: usize,
    }

    impl RowSink for Failing {
        fn begin(&mut self, _: &[String]) -> io::Result<()> {
            Ok(())
        }
        fn row(&mut self, _: &[f64]) -> io::Result<()> {
            self.rows += 1;
            if self.rows == self.fail_at {
                return Err(io::Error::new(io::ErrorKind::StorageFull, "disk full"));
            }
            Ok(())
        }
    }

    fn rows(n: usize) -> impl Iterator<Item = [f64; 3]> {
        (0..n).map(|i| [i as f64 * 1e-3, i as f64, -(i as f64) / 7.0])
    }

    #[test]
    fn every_row_arrives_in_order_as_the_inner_sink_would_have_had_it() {
        let names = ["t", "a", "b"].map(String::from);
        let mut direct = CsvRows::new(Vec::new());
        let mut background = BackgroundSink::new(CsvRows::new(Vec::new())).unwrap();
        direct.begin(&names).unwrap();
        background.begin(&names).unwrap();
        // Not a whole number of blocks: the last part goes at `finish`.
        for r in rows(3 * BLOCK_ROWS + 17) {
            direct.row(&r).unwrap();
            background.row(&r).unwrap();
        }
        let written = background.finish().unwrap().into_inner();
        assert_eq!(written, direct.into_inner());
    }

    #[test]
    fn rows_of_another_width_keep_their_width() {
        let mut background = BackgroundSink::new(TimeSeries::new(Vec::new())).unwrap();
        background.begin(&["t".into(), "a".into()]).unwrap();
        background.row(&[0.0, 1.0]).unwrap();
        background.row(&[1.0, 2.0]).unwrap();
        let series = background.finish().unwrap();
        assert_eq!(series.rows(), 2);
        assert_eq!(series.row(1), &[1.0, 2.0]);
    }

    #[test]
    fn an_inner_error_reaches_the_run_with_the_time_of_the_row_that_failed() {
        let fail_at = BLOCK_ROWS + 5;
        let mut background = BackgroundSink::new(Failing { rows: 0, fail_at }).unwrap();
        background.begin(&[]).unwrap();
        let mut first_error = None;
        for r in rows(40 * BLOCK_ROWS) {
            let result = background.row(&r).and_then(|_| background.keep_going());
            if let Err(e) = result {
                first_error = Some(e);
                break;
            }
        }
        let e = first_error.expect("the run hears of the error before it ends");
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        let t = (fail_at - 1) as f64 * 1e-3;
        assert!(e.to_string().contains(&format!("t = {t} s")), "{e}");
    }

    #[test]
    fn an_error_in_the_last_rows_comes_from_finish() {
        let mut background = BackgroundSink::new(Failing {
            rows: 0,
            fail_at: 3,
        })
        .unwrap();
        background.begin(&[]).unwrap();
        for r in rows(10) {
            background.row(&r).unwrap();
        }
        let e = background.finish().err().expect("the failure");
        assert!(e.to_string().contains("disk full"), "{e}");
    }

    #[test]
    fn a_sink_dropped_unfinished_stops_its_thread() {
        let mut background = BackgroundSink::new(CsvRows::new(Vec::new())).unwrap();
        background.begin(&["t".into()]).unwrap();
        background.row(&[0.0]).unwrap();
        drop(background);
    }
}
