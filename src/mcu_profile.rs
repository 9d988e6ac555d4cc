//! Where the instructions of a control step go on the MCU: the firmware's cost build run under
//! QEMU with an execution trace (`-singlestep -d exec,nochain`: one log line per executed
//! instruction, naming its address), cut into the cost build's timed stretches at its
//! `cost_mark` calls, each address mapped to its instruction and function with `llvm-objdump`.
//! From the same trace, a cycle upper bound per instruction (Cortex-M4 timings, [`cycles`]).

use firmware_link::host::Machine;
use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};

/// The LLVM tool `name` of the Rust toolchain (`rustup component add llvm-tools`).
pub fn llvm_tool(name: &str) -> Result<PathBuf, String> {
    let out = |args: &[&str]| -> Result<String, String> {
        let o = Process::new("rustc")
            .args(args)
            .output()
            .map_err(|e| format!("rustc {}: {e}", args.join(" ")))?;
        Ok(String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let sysroot = out(&["--print", "sysroot"])?;
    let vv = out(&["-vV"])?;
    let host = vv
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .ok_or("rustc -vV names no host")?;
    let path = Path::new(&sysroot)
        .join("lib/rustlib")
        .join(host)
        .join("bin")
        .join(name);
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!(
            "{} not found: `rustup component add llvm-tools`",
            path.display()
        ))
    }
}

/// One instruction of the ELF.
#[derive(Clone, Debug, PartialEq)]
pub struct Insn {
    /// Length, bytes (2 or 4).
    pub size: u32,
    /// Mnemonic as `llvm-objdump` prints it (`vdiv.f32`, `ldr.w`, `pop`).
    pub mnemonic: String,
    /// Operands as printed.
    pub operands: String,
    /// Index of its function in [`Disassembly::functions`].
    pub function: usize,
}

/// The instructions and function names of an ELF.
#[derive(Clone, Debug, Default)]
pub struct Disassembly {
    /// Instruction at each address.
    pub insns: HashMap<u32, Insn>,
    /// Function names (demangled, without the hash).
    pub functions: Vec<String>,
}

/// Parses `llvm-objdump -d -C` output (with the raw bytes, which give each length).
pub fn parse_disassembly(text: &str) -> Disassembly {
    let mut d = Disassembly::default();
    let mut current = None;
    for line in text.lines() {
        if let Some(name) = line
            .strip_suffix(">:")
            .and_then(|l| l.split_once(" <"))
            .map(|(_, n)| n)
        {
            d.functions.push(short_name(name));
            current = Some(d.functions.len() - 1);
            continue;
        }
        let (Some(f), Some((addr, rest))) = (current, line.split_once(':')) else {
            continue;
        };
        let Ok(addr) = u32::from_str_radix(addr.trim(), 16) else {
            continue;
        };
        // `<bytes>\t<mnemonic>\t<operands>`: the bytes are groups of four hex digits.
        let mut fields = rest.split('\t').map(str::trim);
        let bytes = fields.next().unwrap_or("");
        let size = bytes
            .split_whitespace()
            .map(|g| g.len() as u32 / 2)
            .sum::<u32>();
        let mnemonic = fields.next().unwrap_or("").to_string();
        if size == 0 || mnemonic.is_empty() {
            continue;
        }
        let operands = fields.next().unwrap_or("").to_string();
        d.insns.insert(
            addr,
            Insn {
                size,
                mnemonic,
                operands,
                function: f,
            },
        );
    }
    d
}

/// A demangled name without its trailing `::h<hash>`, and with the escapes of the legacy
/// mangling that `llvm-objdump -C` leaves in generic paths (`$LT$`, `$GT$`, ...) undone.
fn short_name(name: &str) -> String {
    let name = match name.rsplit_once("::h") {
        Some((head, hash)) if hash.len() == 16 && hash.bytes().all(|b| b.is_ascii_hexdigit()) => {
            head
        }
        _ => name,
    };
    [
        ("$LT$", "<"),
        ("$GT$", ">"),
        ("$C$", ","),
        ("$u20$", " "),
        ("$u7b$", "{"),
        ("$u7d$", "}"),
        ("$RF$", "&"),
        ("..", "::"),
    ]
    .iter()
    .fold(name.to_string(), |n, (from, to)| n.replace(from, to))
}

/// Disassembles `elf`.
pub fn disassemble(elf: &Path) -> Result<Disassembly, String> {
    let objdump = llvm_tool("llvm-objdump")?;
    let out = Process::new(&objdump)
        .args(["-d", "-C"])
        .arg(elf)
        .output()
        .map_err(|e| format!("{}: {e}", objdump.display()))?;
    if !out.status.success() {
        return Err(format!(
            "llvm-objdump {}: {}",
            elf.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(parse_disassembly(&String::from_utf8_lossy(&out.stdout)))
}

/// Upper bound of the cycles `insn` takes on a Cortex-M4F with zero-wait-state memory;
/// `taken`: the next instruction executed is not the one after it (a branch, or a write to
/// the PC, that was taken). From the Cortex-M4 TRM (ARM DDI 0439B), table 3-1 (processor)
/// and table 7-1 (FPU), each at its largest: `VDIV.F32` and `VSQRT.F32` 14; `VMLA`-type 3;
/// `VLDR`/`VSTR` 2, `VLDM`/`VSTM`/`VPUSH`/`VPOP` 1 + one per word; `VMOV` of two core registers
/// 2; other FPU instructions 1; `LDR`/`STR` (any width) 2, `LDRD`/`STRD` 3, `LDM`/`STM`/
/// `PUSH`/`POP` 1 + one per register; `SDIV`/`UDIV` 12; multiplies taken at 2; any taken
/// branch or PC write 3 more (pipeline refill P at its largest, 3), `TBB`/`TBH` 2 + 3;
/// everything else 1.
pub fn cycles(insn: &Insn, taken: bool) -> u32 {
    let m = insn.mnemonic.as_str();
    let base = m.split('.').next().unwrap_or(m);
    let ops = insn.operands.as_str();
    let list = register_list(ops);
    let refill = if taken { 3 } else { 0 };
    let writes_pc = ops.starts_with("pc") || list.iter().any(|r| *r == "pc");
    let fixed = match base {
        "vdiv" | "vsqrt" => 14,
        "vmla" | "vmls" | "vnmla" | "vnmls" | "vfma" | "vfms" | "vfnma" | "vfnms" => 3,
        "vldr" | "vstr" => 2,
        "vmov" => {
            // `vmov r0, r1, d0` / `vmov s0, s1, r0, r1`: two core registers.
            let core = ops
                .split(',')
                .filter(|o| {
                    let o = o.trim();
                    o.starts_with('r') || o == "lr" || o == "ip" || o == "sp"
                })
                .count();
            if core >= 2 {
                2
            } else {
                1
            }
        }
        "ldrd" | "strd" => 3,
        "sdiv" | "udiv" => 12,
        "tbb" | "tbh" => 2,
        _ if base.starts_with("vldm")
            || base.starts_with("vstm")
            || base == "vpush"
            || base == "vpop" =>
        {
            1 + list
                .iter()
                .map(|r| if r.starts_with('d') { 2 } else { 1 })
                .sum::<u32>()
        }
        _ if base.starts_with("ldm")
            || base.starts_with("stm")
            || base == "push"
            || base == "pop" =>
        {
            1 + list.len() as u32
        }
        _ if base.starts_with("ldr") || base.starts_with("str") => 2,
        _ if base.contains("mul") || base.contains("mla") || base.contains("mls") => 2,
        _ => 1,
    };
    let branch = is_branch(base) || writes_pc;
    fixed + if branch { refill } else { 0 }
}

/// Whether `base` (a mnemonic without its width suffix) is a branch.
fn is_branch(base: &str) -> bool {
    const CONDS: [&str; 14] = [
        "eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt",
    ];
    matches!(
        base,
        "b" | "bl" | "blx" | "bx" | "cbz" | "cbnz" | "tbb" | "tbh" | "bgt" | "ble" | "bal"
    ) || base.strip_prefix('b').is_some_and(|c| CONDS.contains(&c))
}

/// The registers of a `{...}` list in `ops`, expanded (`{d8, d9}`, `{r4-r7}` as LLVM may print).
fn register_list(ops: &str) -> Vec<String> {
    let Some(inner) = ops
        .split_once('{')
        .and_then(|(_, r)| r.split_once('}'))
        .map(|(l, _)| l)
    else {
        return Vec::new();
    };
    let mut regs = Vec::new();
    for item in inner.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match item.split_once('-') {
            Some((a, b)) => {
                let prefix: String = a.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
                let (lo, hi) = (
                    a[prefix.len()..].parse::<u32>().unwrap_or(0),
                    b.trim_start_matches(|c: char| c.is_ascii_alphabetic())
                        .parse::<u32>()
                        .unwrap_or(0),
                );
                for n in lo..=hi.max(lo) {
                    regs.push(format!("{prefix}{n}"));
                }
            }
            None => regs.push(item.to_string()),
        }
    }
    regs
}

/// What one stretch of the trace executed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stretch {
    /// Instructions executed.
    pub instructions: u64,
    /// Upper bound of their cycles ([`cycles`]).
    pub cycles: u64,
    /// `VDIV` executed.
    pub divides: u64,
    /// `VSQRT` executed.
    pub square_roots: u64,
    /// Instructions per function (its own, not its callees').
    pub own: HashMap<usize, u64>,
    /// Instructions per function with those of the functions it called (call stack from the
    /// trace's `bl`/`blx` and their return addresses).
    pub inclusive: HashMap<usize, u64>,
}

/// Accumulates a trace, one executed address at a time.
struct Profiler<'a> {
    d: &'a Disassembly,
    mark: u32,
    stretches: Vec<Stretch>,
    /// Previous instruction (address and what it is), for the taken-branch test.
    last: Option<(u32, &'a Insn)>,
    /// Return addresses and the caller's function of every open call.
    stack: Vec<(u32, usize)>,
    seen: Vec<usize>,
}

impl<'a> Profiler<'a> {
    fn finish_last(&mut self, next: Option<u32>) {
        if let (Some((pc, insn)), Some(s)) = (self.last.take(), self.stretches.last_mut()) {
            let taken = next.is_some_and(|n| n != pc + insn.size);
            s.cycles += u64::from(cycles(insn, taken));
        }
    }

    fn step(&mut self, pc: u32) {
        self.finish_last(Some(pc));
        if pc == self.mark {
            self.stretches.push(Stretch::default());
            self.stack.clear();
        }
        let Some(insn) = self.d.insns.get(&pc) else {
            return;
        };
        let Some(s) = self.stretches.last_mut() else {
            return;
        };
        if let Some(i) = self.stack.iter().rposition(|&(ret, _)| ret == pc) {
            self.stack.truncate(i);
        }
        s.instructions += 1;
        let base = insn.mnemonic.split('.').next().unwrap_or("");
        s.divides += u64::from(base == "vdiv");
        s.square_roots += u64::from(base == "vsqrt");
        *s.own.entry(insn.function).or_default() += 1;
        self.seen.clear();
        self.seen.push(insn.function);
        for &(_, f) in &self.stack {
            if !self.seen.contains(&f) {
                self.seen.push(f);
            }
        }
        for &f in &self.seen {
            *s.inclusive.entry(f).or_default() += 1;
        }
        if base == "bl" || base == "blx" {
            self.stack.push((pc + insn.size, insn.function));
        }
        self.last = Some((pc, insn));
    }
}

/// The executed address of a QEMU `-d exec` line,
/// `Trace 0: 0x7f.. [00000000/000004d2/00000000/ff200000] name`.
pub fn trace_pc(line: &str) -> Option<u32> {
    let rest = line.strip_prefix("Trace ")?;
    let fields = rest.split_once('[')?.1.split_once(']')?.0;
    u32::from_str_radix(fields.split('/').nth(1)?, 16).ok()
}

/// Cuts a trace (one executed address after another) into the stretches between executions of
/// the address `mark`; what runs before the first mark is dropped.
pub fn profile_trace(
    d: &Disassembly,
    mark: u32,
    pcs: impl IntoIterator<Item = u32>,
) -> Vec<Stretch> {
    let mut p = Profiler {
        d,
        mark,
        stretches: Vec::new(),
        last: None,
        stack: Vec::new(),
        seen: Vec::new(),
    };
    for pc in pcs {
        p.step(pc);
    }
    p.finish_last(None);
    p.stretches
}

/// The trace of one run of `machine`'s cost build `elf`, cut at `cost_mark`, and what the
/// build printed.
pub fn trace(machine: Machine, elf: &Path) -> Result<(Vec<Stretch>, Disassembly, String), String> {
    let d = disassemble(elf)?;
    let mark = d
        .insns
        .iter()
        .filter(|(_, i)| d.functions[i.function] == "cost_mark")
        .map(|(&a, _)| a)
        .min()
        .ok_or_else(|| format!("{}: no function cost_mark", elf.display()))?;
    let mut child = Process::new("qemu-system-arm")
        .args(machine.args())
        .args(["-icount", "shift=0", "-singlestep", "-display", "none"])
        .args(["-monitor", "none", "-serial", "null"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-d", "exec,nochain", "-D", "/dev/stderr"])
        .arg("-kernel")
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("qemu-system-arm: {e}"))?;
    let mut stdout = child.stdout.take().ok_or("no stdout")?;
    let printed = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let stderr = child.stderr.take().ok_or("no stderr")?;
    let pcs = BufReader::with_capacity(1 << 20, stderr)
        .lines()
        .map_while(Result::ok)
        .filter_map(|l| trace_pc(&l));
    let stretches = profile_trace(&d, mark, pcs);
    let status = child.wait().map_err(|e| e.to_string())?;
    let printed = printed.join().unwrap_or_default();
    if !status.success() {
        return Err(format!("cost build exited with {status}: {printed}"));
    }
    Ok((stretches, d, printed))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn insn(mnemonic: &str, operands: &str, size: u32) -> Insn {
        Insn {
            size,
            mnemonic: mnemonic.into(),
            operands: operands.into(),
            function: 0,
        }
    }

    /// Cortex-M4 TRM (ARM DDI 0439B) table 7-1: VDIV.F32 and VSQRT.F32 take 14 cycles, VADD 1.
    #[test]
    fn fpu_divide_and_square_root_take_fourteen_cycles() {
        assert_eq!(cycles(&insn("vdiv.f32", "s0, s1, s2", 4), false), 14);
        assert_eq!(cycles(&insn("vsqrt.f32", "s0, s0", 4), false), 14);
        assert_eq!(cycles(&insn("vadd.f32", "s0, s1, s2", 4), false), 1);
        // VPUSH of two D registers moves four words: 1 + 4.
        assert_eq!(cycles(&insn("vpush", "{d8, d9}", 4), false), 5);
    }

    /// Table 3-1: POP of N registers is 1 + N, with the PC 1 + N + P (P at most 3); a branch
    /// not taken is 1 cycle, taken 1 + P.
    #[test]
    fn pops_and_branches_count_the_pipeline_refill_when_taken() {
        assert_eq!(cycles(&insn("pop", "{r4, r5, r7, pc}", 2), true), 1 + 4 + 3);
        assert_eq!(cycles(&insn("pop", "{r4-r7}", 2), false), 1 + 4);
        assert_eq!(cycles(&insn("bne", "0x400", 2), false), 1);
        assert_eq!(cycles(&insn("bne", "0x400", 2), true), 4);
        assert_eq!(cycles(&insn("bl", "0x400", 4), true), 4);
        // A taken `add` to a register other than the PC is no branch.
        assert_eq!(cycles(&insn("adds", "r0, #1", 2), true), 1);
    }

    /// A made-up listing: two functions; `f` calls `g`, which returns.
    const LISTING: &str = "
00000400 <f>:
     400: b580         \tpush\t{r7, lr}
     402: f000 f803    \tbl\t0x40c <g>
     406: bd80         \tpop\t{r7, pc}
0000040c <core::fmt::Renderer$LT$R$GT$::g::h0123456789abcdef>:
     40c: ee80 0a01    \tvdiv.f32\ts0, s0, s2
     410: 4770         \tbx\tlr
";

    #[test]
    fn the_listing_gives_lengths_and_functions() {
        let d = parse_disassembly(LISTING);
        assert_eq!(d.functions, ["f", "core::fmt::Renderer<R>::g"]);
        assert_eq!(d.insns[&0x402].size, 4);
        assert_eq!(d.insns[&0x400].size, 2);
        assert_eq!(d.insns[&0x40c].mnemonic, "vdiv.f32");
        assert_eq!(d.insns[&0x40c].function, 1);
    }

    /// The trace `f` -> `g` -> `f`, marked before and after: one stretch of five instructions,
    /// one divide, two of them in `g` and all five in `f` with its callee.
    #[test]
    fn a_trace_is_cut_at_the_mark_and_attributed_to_callers() {
        let d = parse_disassembly(LISTING);
        let s = profile_trace(&d, 0x400, [0x400, 0x402, 0x40c, 0x410, 0x406]);
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].instructions, 5);
        assert_eq!(s[0].divides, 1);
        assert_eq!(s[0].own[&1], 2);
        assert_eq!(s[0].own[&0], 3);
        assert_eq!(s[0].inclusive[&0], 5);
        assert_eq!(s[0].inclusive[&1], 2);
        // push 1+2, bl taken 4, vdiv 14, bx taken 4, pop with pc (last: not taken) 1+2.
        assert_eq!(s[0].cycles, 3 + 4 + 14 + 4 + 3);
    }

    #[test]
    fn a_qemu_exec_line_names_the_address() {
        let line = "Trace 0: 0x7f1234 [00000000/000004d2/00000000/ff200000] main";
        assert_eq!(trace_pc(line), Some(0x4d2));
        assert_eq!(trace_pc("Linking TBs"), None);
    }
}
