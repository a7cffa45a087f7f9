#!/usr/bin/python3
"""Worst-case main-stack depth of a Cortex-M firmware image, from GCC's call graph.

    tools/stack-usage.py [--entry NAME]... [--budget BYTES] IMAGE.elf BUILD_DIR

The cross builds compile with -fstack-usage -fcallgraph-info=su (the toolchain file), so
every object has a .ci file beside it: each function's frame in bytes and its calls. This
walks the graph from the entry points (default: the reset handler's chain, main, and every
interrupt handler in the vector table) and prints the deepest chain, frame by frame.

What the .ci files do not know is filled in from the linked ELF:
- functions without a .ci (newlib, libgcc, and objects ccache restored: ccache 4.7 keeps
  the .su but not the .ci) are read from the disassembly: their frame is the sum of every
  push, vpush, `sub sp, #n` and `str …, [sp, #-n]!` in it (an upper bound when a function
  pushes on separate paths), their calls its `bl`/`b.w`;
- an indirect call (a virtual call through a HAL or app interface) is resolved by its
  vtable slot (the `ldr rN, [rX, #slot]` before the `blx rN`): it may reach the function
  at that slot of any vtable in the image, and is charged the deepest. Two limits keep
  this from chaining unrelated interfaces: an object's method does not re-enter the same
  object's interface, and the app's own interfaces (ModelSource, UpdateStore: the
  vtables in pvg::app) are reached only from ControllerApp and UpdateSession, the only
  code that holds them. A call whose slot is not found is charged every vtable function
  (and said so).
- an exception entry stacks 32 B (104 B with the FPU's lazily saved context) on the
  main stack, on top of whatever runs when it comes: the interrupt handlers' worst chain
  plus that frame is added once. That assumes interrupts do not nest; a board that lets
  one handler preempt another must add the preempting chains.

Recursion is reported and its frames counted once: the only recursion in these images is
std::sort's introsort in the timing image's percentiles: at most 2 log2 n = 27 levels of
48 B for its 10 000 samples (1.3 KB from main), well below that image's deepest chain.
The app has none. Exits 1 if a frame is dynamic (alloca, a variable-length
array) or, with --budget, if the worst depth exceeds it. Debian's python3 only (no PyPI).
"""
import argparse
import glob
import os
import re
import subprocess
import sys

NM = "arm-none-eabi-nm"
# The app's own interfaces (ModelSource, UpdateStore; core/include/pvg/app/boot.hpp,
# update_session.hpp) are implemented in pvg::app (ImageBoot) and called only by the
# controller app and the update session; every other indirect call is a HAL interface.
APP_INTERFACE_VTABLES = re.compile(r"_ZTVN3pvg3app")
APP_INTERFACE_CALLERS = re.compile(r"pvg::app::(ControllerApp|UpdateSession)\b")
OBJDUMP = "arm-none-eabi-objdump"


def linked_call_graphs(elf, build_dir):
    """The .ci files of the objects the linker map (IMAGE.map beside the ELF) says went
    into the image: `dir/libNAME.a(member.obj)` lives in dir/CMakeFiles/NAME.dir/."""
    map_path = os.path.splitext(elf)[0] + ".map"
    with open(map_path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    paths = set()
    for folder, name, member in set(re.findall(r"(\S*?)/?lib([\w.-]+)\.a\(([^)]+\.obj)\)", text)):
        stem = member[: -len(".obj")]
        paths.update(glob.glob(os.path.join(build_dir, folder, "CMakeFiles", name + ".dir", "**", stem + ".ci"),
                               recursive=True))
    for obj in set(re.findall(r"(?<![(\w])([\w./-]+\.obj)\b", text)):
        ci = os.path.join(build_dir, obj[: -len(".obj")] + ".ci")
        if os.path.exists(ci):
            paths.add(ci)
    return sorted(paths)


def read_call_graphs(ci_paths):
    """frames[title] = (bytes, qualifier), calls[title] = [titles], names[title] = demangled."""
    frames, calls, names = {}, {}, {}
    node_re = re.compile(r'node: \{ title: "([^"]+)" label: "((?:[^"\\]|\\.)*)"')
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    size_re = re.compile(r"\\n(\d+) bytes \(([a-z,]+)\)$")
    for path in ci_paths:
        with open(path, encoding="utf-8", errors="replace") as f:
            for line in f:
                m = node_re.match(line)
                if m:
                    s = size_re.search(m.group(2))
                    if s:
                        frames[m.group(1)] = (int(s.group(1)), s.group(2))
                        names[m.group(1)] = m.group(2).split("\\n")[0]
                        calls.setdefault(m.group(1), [])
                    continue
                m = edge_re.match(line)
                if m:
                    calls.setdefault(m.group(1), []).append(m.group(2))
    return frames, calls, names


def bare(title):
    """A local function's title is "file:symbol"; the ELF knows it as "symbol"."""
    return title.rsplit(":", 1)[-1]


class Image:
    """What the linked ELF says: its functions, vtable targets, vectors and disassembly."""

    def __init__(self, elf):
        self.addr_to_func = {}
        self.func_addr = {}
        objects = []
        for line in subprocess.run([NM, "-S", elf], capture_output=True, text=True, check=True).stdout.splitlines():
            parts = line.split()
            if len(parts) == 4:
                addr, size, kind, name = int(parts[0], 16), int(parts[1], 16), parts[2], parts[3]
                if kind in "tTwW":
                    self.addr_to_func[addr & ~1] = name
                    self.func_addr[name] = addr & ~1
                elif name.startswith("_ZTV") or name == "pvg_vector_table":
                    objects.append((name, addr, size))
        self.words = self._words(elf, objects)
        self.vtable_funcs = {}  # function -> the vtable (class) it is in
        self.slots = {}         # slot offset in bytes -> functions at it, in any (sub-)vtable
        self.vector_funcs = set()
        for name, addr, size in objects:
            funcs = [self.addr_to_func.get(self.words.get(a, 0) & ~1) for a in range(addr, addr + size, 4)]
            if name == "pvg_vector_table":
                self.vector_funcs.update(f for f in funcs if f)
                continue
            # A vtable is offset-to-top, a null type-info slot (-fno-rtti), then the
            # function slots; a class with two bases has a second one after the first.
            start = None
            for i, f in enumerate(funcs):
                if f is None:
                    start = None
                    continue
                if start is None:
                    start = i
                self.vtable_funcs[f] = name
                self.slots.setdefault(4 * (i - start), set()).add(f)
        self.disassembly = self._disassemble(elf)
        self.dynamic = set()  # library functions whose frame has no fixed size

    @staticmethod
    def _words(elf, objects):
        words = {}
        for name, addr, size in objects:
            section = ".vectors" if name == "pvg_vector_table" else ".text"
            out = subprocess.run([OBJDUMP, "-s", "-j", section, f"--start-address={addr}",
                                  f"--stop-address={addr + size}", elf],
                                 capture_output=True, text=True, check=True).stdout
            for line in out.splitlines():
                m = re.match(r"^ ([0-9a-f]{4,8}) ((?:[0-9a-f]{8} ?){1,4})", line)
                if not m:
                    continue
                base = int(m.group(1), 16)
                for i, w in enumerate(m.group(2).split()):
                    words[base + 4 * i] = int.from_bytes(bytes.fromhex(w), "little")
        return words

    @staticmethod
    def _disassemble(elf):
        funcs, current = {}, None
        out = subprocess.run([OBJDUMP, "-d", "--no-show-raw-insn", elf], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
            if m:
                current = funcs.setdefault(m.group(1), [])
            elif current is not None and "\t" in line:
                current.append(line.split("\t", 1)[1])
        return funcs

    def indirect_slots(self, name):
        """The vtable slot offsets of the function's indirect calls (`ldr rN, [rX, #off]`
        then `blx rN`), or None when one of them is not a load from a vtable."""
        insns = self.disassembly.get(name, [])
        slots = set()
        for i, insn in enumerate(insns):
            op, _, args = insn.partition("\t")
            if op.strip() != "blx" or not args.strip().startswith("r"):
                continue
            reg = args.strip().split()[0]
            found = None
            for prior in reversed(insns[max(0, i - 40):i]):
                pop, _, pargs = prior.partition("\t")
                pargs = pargs.strip()
                if not pargs.startswith(reg + ","):
                    continue
                m = re.match(r"ldr(\.w)?$", pop.strip()) and re.match(re.escape(reg) + r", \[r\d+(?:, #(\d+))?\]$", pargs)
                if m:
                    found = int(m.group(1) or 0)
                break  # the last write of the register decides
            if found is None:
                return None
            slots.add(found)
        return slots

    def library_frame(self, name):
        """(bytes, callees, makes_indirect_call) of a function compiled without a .ci."""
        frame, callees, indirect = 0, [], False
        for insn in self.disassembly.get(name, []):
            op, _, args = insn.partition("\t")
            op = op.strip()
            if op in ("push", "push.w") or (op.startswith("stmdb") and args.startswith("sp!")):
                frame += 4 * count_registers(args)
            elif op == "vpush":
                frame += (8 if "d" in args else 4) * count_registers(args)
            elif re.match(r"sub(s|w)?(\.w)?$", op) and re.match(r"sp, (sp, )?#\d+", args):
                frame += int(args.rsplit("#", 1)[1].split()[0])
            elif re.match(r"sub(s|w)?(\.w)?$", op) and re.match(r"sp, (sp, )?r", args):
                self.dynamic.add(name)  # sp moved by a register: alloca or a variable-length array
            elif op.startswith("str") and re.search(r"\[sp, #-(\d+)\]!", args):
                frame += int(re.search(r"\[sp, #-(\d+)\]!", args).group(1))
            elif op in ("bl", "b.w", "b") and "<" in args:
                target = args.split("<", 1)[1].split(">")[0]
                if "+" not in target and target != name:
                    callees.append(target)
            elif op == "blx":
                indirect = True
        return frame, callees, indirect


def count_registers(reglist):
    count = 0
    for item in reglist.strip("{} ").split(","):
        item = item.strip()
        m = re.match(r"([rsd])(\d+)-[rsd](\d+)", item)
        count += int(m.group(3)) - int(m.group(2)) + 1 if m else 1
    return count


class Analysis:
    def __init__(self, frames, calls, names, image):
        self.frames, self.calls, self.names, self.image = frames, calls, names, image
        self.by_bare = {}
        for t in frames:
            self.by_bare.setdefault(bare(t), []).append(t)
        self.problems = []
        self.unresolved = set()
        self.recursion = set()
        self.memo = {}

    def node_info(self, title):
        """(frame bytes, direct callees as titles, indirect?) of one function."""
        if title in self.frames:
            size, qualifier = self.frames[title]
            if "dynamic" in qualifier and "bounded" not in qualifier:
                self.problems.append(f"dynamic stack frame: {self.names.get(title, title)}")
            callees = [c for c in self.calls.get(title, []) if c != "__indirect_call"]
            return size, callees, "__indirect_call" in self.calls.get(title, [])
        if title in self.image.disassembly:
            return self.image.library_frame(title)
        return 0, [], False  # declared but not linked (dropped, or resolved to a builtin)

    def resolve(self, callee, caller):
        """The titles a call names: a local function in the caller's file first."""
        if callee in self.frames:
            return [callee]
        prefix = caller.rsplit(":", 1)[0] + ":" if ":" in caller else None
        if prefix and prefix + callee in self.frames:
            return [prefix + callee]
        return self.by_bare.get(callee, [callee])

    def worst(self, title, on_chain, virtuals):
        """(depth in bytes, chain) of the deepest path from title. virtuals: the vtable
        functions already on the chain (not re-entered through an indirect call)."""
        key = (title, virtuals)
        if key in self.memo:
            return self.memo[key]
        if title in on_chain:
            self.recursion.add(title)
            return 0, []
        frame, callees, indirect = self.node_info(title)
        on_chain = on_chain | {title}
        best = (0, [])
        for c in callees:
            for t in self.resolve(c, title):
                best = max(best, self.worst(t, on_chain, virtuals), key=lambda r: r[0])
        if indirect:
            slots = self.image.indirect_slots(bare(title))
            if slots is None:
                self.unresolved.add(title)
                candidates = set(self.image.vtable_funcs)
            else:
                candidates = set().union(*(self.image.slots.get(k, set()) for k in slots)) if slots else set()
            app_caller = APP_INTERFACE_CALLERS.search(self.label(title)) is not None
            for v in sorted(candidates):
                if self.image.vtable_funcs[v] in virtuals:
                    continue  # an object's interface method does not re-enter that object
                if APP_INTERFACE_VTABLES.match(self.image.vtable_funcs[v]) and not app_caller:
                    continue
                for t in self.resolve(v, title):
                    if t in on_chain:
                        continue
                    d, chain = self.worst(t, on_chain, virtuals | frozenset([self.image.vtable_funcs[v]]))
                    if d > best[0]:
                        best = (d, ["(indirect)"] + chain)
        result = (frame + best[0], [(title, frame)] + best[1])
        self.memo[key] = result
        return result

    def label(self, title):
        return self.names.get(title, title)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("elf")
    ap.add_argument("build_dir")
    ap.add_argument("--entry", action="append", help="entry function (mangled name); default: reset, main, handlers")
    ap.add_argument("--budget", type=int, help="fail if the worst depth (bytes) exceeds this")
    ap.add_argument("--chain", action="store_true", help="print the worst chain frame by frame")
    args = ap.parse_args()

    frames, calls, names = read_call_graphs(linked_call_graphs(args.elf, args.build_dir))
    if not frames:
        # Every object came from ccache (which keeps no .ci) or the build has no call-graph
        # flags: the whole graph from the disassembly, each frame an upper bound (above).
        print(f"stack-usage.py: no .ci files for {os.path.basename(args.elf)}: every function from the disassembly")
    image = Image(args.elf)
    analysis = Analysis(frames, calls, names, image)

    # The thread: the reset handler calls pvg_runtime_init, then main, then pvg_runtime_exit.
    thread = args.entry or ["pvg_runtime_init", "main", "pvg_runtime_exit"]
    def entry_worst(e):
        return max((analysis.worst(t, frozenset(), frozenset()) for t in analysis.resolve(e, "")), key=lambda r: r[0])
    per_entry = [(e, entry_worst(e)) for e in thread]
    thread_worst = max((r for _, r in per_entry), key=lambda r: r[0])
    handlers = [] if args.entry else sorted(
        f for f in image.vector_funcs if f not in ("pvg_reset_handler", "pvg_fault_entry") and f in image.disassembly)
    handler_worst = max((entry_worst(h) for h in handlers),
                        key=lambda r: r[0], default=(0, []))
    attributes = subprocess.run(["arm-none-eabi-readelf", "-A", args.elf], capture_output=True, text=True).stdout
    fpu = "Tag_FP_arch" in attributes
    exception_frame = (104 if fpu else 32) if handlers else 0
    total = thread_worst[0] + (handler_worst[0] + exception_frame if handlers else 0)

    name = os.path.basename(args.elf)
    print(f"{name}: worst main-stack depth {total} B = thread {thread_worst[0]} B"
          + (f" + exception frame {exception_frame} B + handler {handler_worst[0]} B "
             f"({analysis.label(handler_worst[1][0][0]) if handler_worst[1] else '-'})" if handlers else ""))
    if args.chain:
        for e, (d, _) in per_entry:
            print(f"  entry {e}: {d} B")
        depth = 0
        for step in thread_worst[1]:
            if step == "(indirect)":
                print("           (indirect call)")
                continue
            title, frame = step
            depth += frame
            print(f"  {depth:6d} {frame:6d}  {analysis.label(title)[:110]}")
    for t in sorted(image.dynamic):
        analysis.problems.append(f"dynamic stack frame: {t}")
    for t in sorted(analysis.recursion):
        print(f"{name}: recursion through {analysis.label(t)[:100]} (its frames counted once)")
    for t in sorted(analysis.unresolved) if args.chain else []:
        print(f"{name}: indirect call of unknown slot in {analysis.label(t)[:100]} (charged every vtable function)")
    status = 0
    for p in sorted(set(analysis.problems)):
        print(f"{name}: {p}", file=sys.stderr)
        status = 1
    if args.budget is not None and total > args.budget:
        print(f"{name}: worst depth {total} B exceeds the budget {args.budget} B", file=sys.stderr)
        status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
