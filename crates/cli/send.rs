//! `umbra send FILE.hpgl --port PATH` and `umbra plot ... --port PATH`:
//! HP-GL to a plotter on a serial line, with the plotter's own flow
//! control (docs/plotter.md, "Sending to a plotter").
//!
//! - `enq` (the default): before each chunk, the output-buffer-space query
//!   `ESC . B`; the plotter answers its free space and a CR, and no more
//!   than that is sent. HP's manuals call this a software-checking
//!   handshake.
//! - `xon-xoff`: the plotter is told to send XOFF when 1/4 of its buffer
//!   is left (`ESC . I t;;17:` and `ESC . N ;19:`); bytes go out in bursts
//!   of 16 at the line rate, and stop at XOFF until XON.
//! - `rts-cts`: the port's hardware handshake (the kernel stops sending
//!   while the plotter holds its line low).
//!
//! Ctrl-C stops cleanly: the instruction being sent is finished, then `PU;
//! SP0;` (pen up, pen put away), and the count of instructions sent is
//! printed for `--resume N`, which continues from there (the skipped
//! part's state is sent again without drawing: `plotter::serial::resume`).
//! A second Ctrl-C stops at once.
//!
//! The line is opened with `serialport` (the serial crate most of the
//! ecosystem uses, kept up), default features off: no libudev, since the
//! port is named by the user, never enumerated. It opens a
//! pseudo-terminal as it opens a USB adapter, which is how the tests and
//! `umbra emulate --listen` use it; `signal-hook` catches Ctrl-C.

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use plotter::serial::{self, Answer};
use plotter::Device;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The flow control.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Flow {
    /// Ask the plotter its free buffer space (`ESC . B`) before each chunk.
    Enq,
    /// The plotter sends XOFF when its buffer is nearly full, XON when it has room.
    XonXoff,
    /// Hardware handshake on the RTS/CTS lines.
    RtsCts,
}

/// How to talk to the plotter (shared by `send` and `plot --port`).
#[derive(Args, Debug, Clone)]
pub struct LinkArgs {
    /// Baud rate of the serial line (the plotter's switches must agree), 8N1.
    #[arg(long, default_value_t = 9600, value_name = "N")]
    pub baud: u32,
    /// Flow control: enq (ESC . B queries), xon-xoff, rts-cts.
    #[arg(long, value_enum, default_value_t = Flow::Enq)]
    pub flow: Flow,
    /// Skip the first N instructions (as a stopped transfer said), putting the
    /// plotter's pen, modes and position back as they were without drawing.
    #[arg(long, value_name = "N")]
    pub resume: Option<usize>,
}

#[derive(Args, Debug)]
pub struct SendArgs {
    /// The HP-GL file to send.
    pub file: PathBuf,
    /// The serial port (a device such as /dev/ttyUSB0, or a pseudo-terminal).
    #[arg(long, value_name = "PATH")]
    pub port: PathBuf,
    /// The plotter: its buffer size sets the chunk sizes (see `umbra plot --help`).
    #[arg(long, default_value = "7475a-a4")]
    pub device: String,
    #[command(flatten)]
    pub link: LinkArgs,
}

pub fn run(args: SendArgs) -> Result<()> {
    let device = device(&args.device)?;
    let bytes = read_file(&args.file)?;
    let what = args.file.display().to_string();
    send(&bytes, &args.port, &device, &args.link, &what)
}

/// The device profile called `name`.
pub fn device(name: &str) -> Result<Device> {
    Device::by_name(name)
        .with_context(|| format!("unknown --device {name:?}; known: {}", Device::names()))
}

/// Reads the file to send (at most the 64 MiB a plot may have).
fn read_file(path: &Path) -> Result<Vec<u8>> {
    let limit = plotter::hpgl::MAX_BYTES as u64;
    let f = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut bytes = Vec::new();
    f.take(limit + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    if bytes.len() as u64 > limit {
        bail!(
            "cannot send {}: more than the {} MiB a plot may have",
            path.display(),
            limit >> 20
        );
    }
    Ok(bytes)
}

/// A serial line as the sender uses it.
pub trait Link {
    /// Writes all of `bytes` (blocking while the line holds them back;
    /// gives up with `TimedOut` after a while, to be retried).
    fn send(&mut self, bytes: &[u8]) -> io::Result<usize>;
    /// Waits until everything written has left (`tcdrain`).
    fn drain(&mut self) -> io::Result<()>;
    /// Reads what has arrived, waiting at most `timeout`: 0 bytes when
    /// nothing came.
    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize>;
}

/// A port opened with `serialport`.
struct Port(serialport::TTYPort);

impl Link for Port {
    fn send(&mut self, bytes: &[u8]) -> io::Result<usize> {
        use serialport::SerialPort;
        self.0.set_timeout(Duration::from_millis(100))?;
        self.0.write(bytes)
    }
    fn drain(&mut self) -> io::Result<()> {
        self.0.flush()
    }
    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        use serialport::SerialPort;
        self.0.set_timeout(timeout.max(Duration::from_millis(1)))?;
        match self.0.read(buf) {
            Ok(n) => Ok(n),
            // A wait cut short by a signal (Ctrl-C, which the sender then
            // sees between instructions) is a wait in which nothing came.
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }
}

/// Opens `path` at `baud`, 8N1, with `flow`'s port setting.
fn open(path: &Path, baud: u32, flow: Flow) -> Result<Port> {
    let name = path.to_string_lossy().into_owned();
    let control = match flow {
        Flow::RtsCts => serialport::FlowControl::Hardware,
        // XON/XOFF is handled here, not by the kernel: the plotter's XOFF
        // must not stop our ESC . B queries, and the kernel would pass on
        // bytes it already holds.
        Flow::Enq | Flow::XonXoff => serialport::FlowControl::None,
    };
    let port = serialport::new(&name, baud)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(control)
        .timeout(Duration::from_millis(100))
        .open_native()
        .map_err(|e| {
            let hint = match e.kind() {
                serialport::ErrorKind::NoDevice => {
                    " (no such port: is the plotter's cable plugged in?)"
                }
                serialport::ErrorKind::Io(io::ErrorKind::PermissionDenied) => {
                    " (permission denied: on Linux, join the dialout group)"
                }
                _ => "",
            };
            anyhow::anyhow!("cannot open the serial port {name}: {e}{hint}")
        })?;
    Ok(Port(port))
}

/// Ctrl-C: the first press asks to stop cleanly, the second exits at once.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        for sig in [SIGINT, SIGTERM] {
            // Order matters: the shutdown is armed by a flag the second
            // registration sets.
            let _ = signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&flag));
            let _ = signal_hook::flag::register(sig, Arc::clone(&flag));
        }
    }
    flag
}

/// Sends the HP-GL `bytes` (`what` names them in messages) to the plotter
/// on `port`.
pub fn send(bytes: &[u8], port: &Path, device: &Device, link: &LinkArgs, what: &str) -> Result<()> {
    if !(50..=4_000_000).contains(&link.baud) {
        bail!("--baud {} is out of range: 50..=4000000", link.baud);
    }
    let job = Job::new(bytes, link.resume)?;
    for (k, m) in &job.unrestored {
        eprintln!(
            "umbra: warning: instruction {k} ({m}) of the skipped part moved the pen; \
             the rest may start from another place"
        );
    }
    let mut line = open(port, link.baud, link.flow)?;
    let stop = interrupt_flag();
    let port_name = port.display().to_string();
    let mut sender = Sender {
        job: &job,
        device,
        link,
        stop: &stop,
        bar: progress(job.stream.len() as u64),
        port: &port_name,
    };
    let outcome = sender.run(&mut line);
    sender.bar.finish_and_clear();
    let sent_instr = |sent: usize| job.instructions_at(sent);
    let resume_hint = |k: usize| format!("continue with --resume {k}");
    match outcome {
        Ok(Outcome::Done { seconds, free }) => {
            let room = match free {
                Some(f) => format!("the plotter has {f} bytes free and draws the rest"),
                None => "the plotter did not answer the last ESC . B".to_string(),
            };
            eprintln!(
                "umbra: sent {what} to {port_name}: {} bytes, instructions {} to {} of {}, in {seconds:.1} s; {room}",
                job.stream.len(),
                job.first + 1,
                job.total,
                job.total
            );
            Ok(())
        }
        Ok(Outcome::Stopped { sent }) => {
            let k = sent_instr(sent);
            bail!(
                "stopped by Ctrl-C after {k} of {} instructions ({sent} of {} bytes sent); \
                 PU;SP0; sent after them: the plotter draws what it holds, then puts the pen away; \
                 {}",
                job.total,
                job.stream.len(),
                resume_hint(k)
            )
        }
        Err((sent, e)) => {
            let k = sent_instr(sent);
            Err(e.context(format!(
                "{port_name}: sending stopped after {k} of {} instructions ({sent} bytes); \
                 when the plotter is ready again, {}",
                job.total,
                resume_hint(k)
            )))
        }
    }
}

fn progress(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {bytes}/{total_bytes} {binary_bytes_per_sec}, {eta} left {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// What is sent: the resume prefix (if any) and the rest of the file.
struct Job {
    stream: Vec<u8>,
    /// Instructions of the file skipped (already drawn).
    first: usize,
    /// Instructions in the file.
    total: usize,
    /// Where each instruction of the rest ends in `stream`.
    ends: Vec<usize>,
    /// Where the rest starts in `stream` (the prefix's length).
    rest: usize,
    unrestored: Vec<(usize, String)>,
}

impl Job {
    fn new(bytes: &[u8], resume: Option<usize>) -> Result<Job> {
        let ends = serial::instruction_ends(bytes);
        let total = ends.len();
        let first = resume.unwrap_or(0);
        if first > total {
            bail!("--resume {first}: the file has only {total} instructions");
        }
        let r = serial::resume(bytes, &ends, first);
        let mut stream = r.prefix;
        let rest = stream.len();
        stream.extend_from_slice(&bytes[r.start..]);
        let shift = rest as isize - r.start as isize;
        let ends = ends[first..]
            .iter()
            .map(|&e| (e as isize + shift) as usize)
            .collect();
        Ok(Job {
            stream,
            first,
            total,
            ends,
            rest,
            unrestored: r.unrestored,
        })
    }

    /// The file's instructions wholly sent once `sent` bytes of the
    /// stream are.
    fn instructions_at(&self, sent: usize) -> usize {
        self.first + self.ends.partition_point(|&e| e <= sent)
    }

    /// The first instruction boundary at or after `sent`.
    fn boundary_after(&self, sent: usize) -> usize {
        if sent <= self.rest {
            return self.rest;
        }
        let i = self.ends.partition_point(|&e| e < sent);
        self.ends.get(i).copied().unwrap_or(self.stream.len())
    }
}

enum Outcome {
    Done { seconds: f64, free: Option<u64> },
    Stopped { sent: usize },
}

/// The pen up and put away, after a stop.
const TRAILER: &[u8] = b"PU;SP0;\n";
/// Bytes per write under Xon/Xoff (a UART's FIFO).
const BURST: usize = 16;
/// How long an XOFF may hold the transfer.
const XOFF_LIMIT: Duration = Duration::from_secs(300);

struct Sender<'a> {
    job: &'a Job,
    device: &'a Device,
    link: &'a LinkArgs,
    stop: &'a AtomicBool,
    bar: indicatif::ProgressBar,
    port: &'a str,
}

impl Sender<'_> {
    fn run<L: Link>(&mut self, line: &mut L) -> Result<Outcome, (usize, anyhow::Error)> {
        let start = Instant::now();
        let mut sent = 0usize;
        let mut state = FlowState::new(self.link.baud);
        if self.link.flow == Flow::XonXoff {
            let threshold = (self.device.buffer / 4).clamp(16, 256);
            let setup = format!("\x1b.I{threshold};;17:\x1b.N;19:");
            self.write_all(line, setup.as_bytes()).map_err(|e| (0, e))?;
        }
        let stream = &self.job.stream;
        let mut target = stream.len();
        let mut stopping = false;
        while sent < target {
            if !stopping && self.stop.load(Ordering::SeqCst) {
                stopping = true;
                target = self.job.boundary_after(sent);
                self.bar
                    .set_message("stopping at the end of the instruction");
                continue;
            }
            let n = self
                .step(line, &mut state, &stream[sent..target])
                .map_err(|e| (sent, e))?;
            sent += n;
            self.bar.set_position(sent as u64);
        }
        if stopping {
            // The trailer goes with the same flow control.
            let mut done = 0;
            while done < TRAILER.len() {
                done += self
                    .step(line, &mut state, &TRAILER[done..])
                    .map_err(|e| (sent, e))?;
            }
            let _ = line.drain();
            return Ok(Outcome::Stopped { sent });
        }
        let _ = line.drain();
        // The last query confirms the plotter read everything.
        let free = self.query(line, Duration::from_secs(5)).ok();
        Ok(Outcome::Done {
            seconds: start.elapsed().as_secs_f64(),
            free,
        })
    }

    /// Sends some of `rest` (at least 0 bytes) as the flow control allows.
    fn step<L: Link>(&mut self, line: &mut L, state: &mut FlowState, rest: &[u8]) -> Result<usize> {
        match self.link.flow {
            Flow::Enq => {
                let free = self.query(line, Duration::from_secs(2))? as usize;
                // A chunk worth a query: all that is left, or a fair part
                // of the buffer.
                let worth = rest.len().min((self.device.buffer / 8).clamp(1, 64));
                if free == 0 || free < worth {
                    std::thread::sleep(Duration::from_millis(20));
                    return Ok(0);
                }
                let n = free.min(rest.len());
                self.write_all(line, &rest[..n])?;
                Ok(n)
            }
            Flow::XonXoff => {
                self.watch_xoff(line, state, Duration::ZERO)?;
                if state.paused {
                    if state.paused_since.elapsed() > XOFF_LIMIT {
                        bail!(
                            "the plotter sent XOFF and no XON for {} s",
                            XOFF_LIMIT.as_secs()
                        );
                    }
                    self.watch_xoff(line, state, Duration::from_millis(20))?;
                    return Ok(0);
                }
                let allowed = state.allowance();
                if allowed == 0 {
                    self.watch_xoff(line, state, Duration::from_millis(2))?;
                    return Ok(0);
                }
                let n = allowed.min(BURST).min(rest.len());
                self.write_all(line, &rest[..n])?;
                state.took(n);
                Ok(n)
            }
            Flow::RtsCts => {
                let n = rest.len().min(64);
                match line.send(&rest[..n]) {
                    Ok(k) => Ok(k),
                    Err(e) if e.kind() == io::ErrorKind::TimedOut => Ok(0),
                    Err(e) if e.kind() == io::ErrorKind::Interrupted => Ok(0),
                    Err(e) => Err(anyhow::Error::new(e).context("cannot write to the plotter")),
                }
            }
        }
    }

    /// Reads what the plotter said: XOFF pauses, XON resumes.
    fn watch_xoff<L: Link>(
        &self,
        line: &mut L,
        state: &mut FlowState,
        wait: Duration,
    ) -> Result<()> {
        let mut buf = [0u8; 64];
        let n = line
            .receive(&mut buf, wait)
            .context("cannot read from the plotter")?;
        for &b in &buf[..n] {
            match b {
                0x13 if !state.paused => {
                    state.paused = true;
                    state.paused_since = Instant::now();
                }
                0x11 => {
                    if state.paused {
                        state.restart();
                    }
                    state.paused = false;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Writes all of `bytes`, waiting while the line holds them back (and
    /// giving up after a minute of no progress).
    fn write_all<L: Link>(&self, line: &mut L, mut bytes: &[u8]) -> Result<()> {
        let mut stuck = Instant::now();
        while !bytes.is_empty() {
            match line.send(bytes) {
                Ok(0) => {}
                Ok(n) => {
                    bytes = &bytes[n..];
                    stuck = Instant::now();
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(anyhow::Error::new(e).context("cannot write to the plotter")),
            }
            if stuck.elapsed() > Duration::from_secs(60) {
                bail!("the line took nothing for 60 s (is the plotter holding it, or off?)");
            }
        }
        Ok(())
    }

    /// Asks `ESC . B`; waits `wait` plus the line time for the answer,
    /// three times, before giving up.
    fn query<L: Link>(&self, line: &mut L, wait: Duration) -> Result<u64> {
        let mut buf = [0u8; 64];
        for _ in 0..3 {
            self.write_all(line, serial::BUFFER_SPACE_QUERY)?;
            line.drain().context("cannot write to the plotter")?;
            let deadline = Instant::now() + wait;
            let mut answer = Answer::new();
            while Instant::now() < deadline {
                let left = deadline.saturating_duration_since(Instant::now());
                let n = line
                    .receive(&mut buf, left.min(Duration::from_millis(100)))
                    .context("cannot read from the plotter")?;
                for &b in &buf[..n] {
                    match answer.push(b) {
                        None => {}
                        Some(Ok(v)) => return Ok(v),
                        Some(Err(e)) => bail!("the plotter's answer to ESC . B is garbled: {e}"),
                    }
                }
            }
        }
        bail!(
            "no answer to the buffer-space query (ESC . B) from {} in {} s, three times: \
             is the plotter on and connected (a null-modem cable), is --baud {} what its \
             switches say, and does it understand HP-GL's RS-232 device control? \
             (--flow xon-xoff or rts-cts do without)",
            self.port,
            wait.as_secs() * 3,
            self.link.baud
        )
    }
}

/// The pace and XOFF state of an Xon/Xoff transfer.
struct FlowState {
    baud: u32,
    since: Instant,
    taken: usize,
    paused: bool,
    paused_since: Instant,
}

impl FlowState {
    fn new(baud: u32) -> FlowState {
        FlowState {
            baud,
            since: Instant::now(),
            taken: 0,
            paused: false,
            paused_since: Instant::now(),
        }
    }
    /// Bytes the line could have carried since the pace began (10 bits a
    /// byte), less those sent, plus one burst. A line that went idle (this
    /// process was late: a loaded machine) is not caught up with: the time
    /// it stood idle carried nothing, and catching up would write a burst
    /// of that many bytes at once, more than the plotter can take before
    /// its XOFF arrives. So at most one burst is ever ahead of the line.
    fn allowance(&mut self) -> usize {
        let carried = self.since.elapsed().as_secs_f64() * self.baud as f64 / 10.0;
        if carried as usize > self.taken {
            self.taken = carried as usize;
        }
        (carried as usize + BURST).saturating_sub(self.taken)
    }
    fn took(&mut self, n: usize) {
        self.taken += n;
    }
    fn restart(&mut self) {
        self.since = Instant::now();
        self.taken = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotter::serial::Machine;

    /// A plotter on an in-memory line, on the wall clock (sped up).
    struct Virtual {
        machine: Machine,
        start: Instant,
        speed_up: f64,
        pending: Vec<u8>,
    }

    impl Virtual {
        fn now(&self) -> f64 {
            self.start.elapsed().as_secs_f64() * self.speed_up
        }
    }

    impl Link for Virtual {
        fn send(&mut self, bytes: &[u8]) -> io::Result<usize> {
            let now = self.now();
            self.machine.receive(bytes, now);
            Ok(bytes.len())
        }
        fn drain(&mut self) -> io::Result<()> {
            Ok(())
        }
        fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
            let now = self.now();
            self.machine.advance(now);
            self.pending.extend(self.machine.take_output());
            if self.pending.is_empty() {
                std::thread::sleep(timeout.min(Duration::from_millis(1)));
                return Ok(0);
            }
            let n = buf.len().min(self.pending.len());
            buf[..n].copy_from_slice(&self.pending[..n]);
            self.pending.drain(..n);
            Ok(n)
        }
    }

    fn plot() -> Vec<u8> {
        let mut s = String::from("IN;\nPA;\nPU;\nSP1;\n");
        for i in 0..300 {
            s.push_str(&format!(
                "PU{},{};\nPD{},{},{},{};\n",
                i * 20,
                0,
                i * 20,
                400,
                i * 20 + 10,
                0
            ));
        }
        s.push_str("PU;\nSP0;\n");
        s.into_bytes()
    }

    fn transfer(
        flow: Flow,
        device: &Device,
        resume: Option<usize>,
        stop: bool,
    ) -> (Machine, Result<Outcome, (usize, anyhow::Error)>) {
        let bytes = plot();
        let job = Job::new(&bytes, resume).unwrap();
        let link = LinkArgs {
            baud: 115_200,
            flow,
            resume,
        };
        let flag = AtomicBool::new(stop);
        let mut sender = Sender {
            job: &job,
            device,
            link: &link,
            stop: &flag,
            bar: indicatif::ProgressBar::hidden(),
            port: "test",
        };
        let mut line = Virtual {
            machine: Machine::new(device),
            start: Instant::now(),
            speed_up: 200.0,
            pending: Vec::new(),
        };
        let outcome = sender.run(&mut line);
        (line.machine, outcome)
    }

    #[test]
    fn enq_never_overflows_either_buffer() {
        for name in ["7475a-a4", "7470a-a4"] {
            let d = Device::by_name(name).unwrap();
            let (m, outcome) = transfer(Flow::Enq, &d, None, false);
            assert!(
                matches!(outcome, Ok(Outcome::Done { free: Some(_), .. })),
                "{name}"
            );
            assert_eq!(m.overflow(), None, "{name}");
            assert_eq!(m.accepted(), plot().as_slice(), "{name}");
            assert!(m.queries() > (plot().len() / d.buffer) as u64, "{name}");
        }
    }

    #[test]
    fn xon_xoff_never_overflows() {
        let d = Device::by_name("7470a-a4").unwrap();
        let (m, outcome) = transfer(Flow::XonXoff, &d, None, false);
        assert!(outcome.is_ok());
        assert_eq!(m.overflow(), None);
        assert_eq!(m.accepted(), plot().as_slice());
    }

    #[test]
    fn a_stop_ends_cleanly_and_resume_continues() {
        let d = Device::DEFAULT;
        // Stopped before the first byte: only the trailer.
        let (m, outcome) = transfer(Flow::Enq, &d, None, true);
        assert!(matches!(outcome, Ok(Outcome::Stopped { sent: 0 })));
        assert_eq!(m.accepted(), b"PU;SP0;\n");
        let bytes = plot();
        let job = Job::new(&bytes, Some(1)).unwrap();
        assert_eq!(job.instructions_at(0), 1);
        let (m, outcome) = transfer(Flow::Enq, &d, Some(1), false);
        assert!(outcome.is_ok());
        let mut want = b"IN;PU;\n".to_vec();
        want.extend_from_slice(&bytes[4..]);
        assert_eq!(m.accepted(), want.as_slice());
        assert!(Job::new(&bytes, Some(10_000)).is_err());
    }
}
