/* insn_mix: a QEMU TCG plugin that counts, exactly, the instructions a Cortex-M image
 * executes between calls of a marker function, by class, and turns the mix into a
 * Cortex-M4 cycle range (docs/timing.md, "Cycles at 168 MHz").
 *
 *   qemu-system-arm ... -d plugin -plugin libpvg_qemu_insn_mix.so,marker=0xADDR,skip=N
 *   (or targets/cortex-m/tick-mix.sh, which finds the marker and runs the timing image)
 *
 * marker: address of the first instruction of the marker function (the timing image's
 * pvg::image_test::tick_counter_mark); its executions alternately open and close a
 * region. skip: regions to ignore first (the timing image's 8 calibration regions).
 * At exit it prints the regions' count, the smallest and largest region, and per class
 * the mean count and the mean cycles (low and high bound) per region, on stderr.
 *
 * Debian's QEMU 7.2 has plugin support but ships no qemu-plugin.h, so the few
 * declarations used are written out here (plugin API version 1, QEMU 7.x). */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- QEMU plugin API, version 1 (as in QEMU 7.2's include/qemu/qemu-plugin.h) ---- */
typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t;  /* not read here */
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb* tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void* userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void* userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb* tb);
struct qemu_plugin_insn* qemu_plugin_tb_get_insn(const struct qemu_plugin_tb* tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn* insn);
size_t qemu_plugin_insn_size(const struct qemu_plugin_insn* insn);
char* qemu_plugin_insn_disas(const struct qemu_plugin_insn* insn);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn* insn, qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void* userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void* userdata);
void qemu_plugin_outs(const char* string);
#define PLUGIN_EXPORT __attribute__((visibility("default")))
PLUGIN_EXPORT int qemu_plugin_version = 1;
PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv);

/* ---- Instruction classes and their Cortex-M4 cycle counts ----
 * From the Cortex-M4 Technical Reference Manual (processor and FPU instruction timing):
 * low = best case (load/store pipelined with a neighbour, branch refill P = 1),
 * high = no pipelining (loads/stores 2 cycles), P = 3, SDIV/UDIV 12, and one more cycle
 * for every FP arithmetic result the very next instruction consumes (the TRM's rule).
 * Multiple-register transfers cost 1 + N; a taken branch adds P; wait states are not
 * counted. VFMA/VMLA are 3 cycles in both bounds (the TRM's figure). */
enum Class {
  ALU, MUL, MAC, DIV, LOAD, STORE, LOAD_MULTI, STORE_MULTI, BRANCH, IT,
  FP_ADD, FP_MUL, FP_FMA, FP_DIV, FP_SQRT, FP_CMP, FP_MOVE, FP_LOAD, FP_STORE, FP_LOAD_MULTI, FP_STORE_MULTI,
  CLASS_COUNT
};
static const char* const kName[CLASS_COUNT] = {
    "alu", "mul", "mla/mls", "sdiv/udiv", "ldr", "str", "ldm/pop", "stm/push", "branch", "it",
    "vadd/vsub/vabs/vneg", "vmul/vnmul", "vfma/vmla (fused/chained)", "vdiv", "vsqrt", "vcmp", "vmov/vmrs/vcvt",
    "vldr", "vstr", "vldm/vpop", "vstm/vpush"};
static const unsigned kLow[CLASS_COUNT] = {1, 1, 2, 2, 1, 1, 1, 1, 1, 0, 1, 1, 3, 14, 14, 1, 1, 1, 1, 1, 1};
static const unsigned kHigh[CLASS_COUNT] = {1, 1, 2, 12, 2, 2, 1, 1, 1, 1, 1, 1, 3, 14, 14, 1, 1, 2, 2, 1, 1};

typedef struct {
  uint64_t vaddr;
  uint32_t size;
  uint8_t cls;
  uint8_t regs;  /* registers moved by a multiple transfer */
  bool marker;
  bool writes_pc; /* pop {..., pc}, ldr pc, ... */
  char dest[8];       /* FP arithmetic: the register written, e.g. "s15" */
  char operands[48];  /* everything after the mnemonic */
} Insn;

static uint64_t g_marker;
static uint64_t g_skip;
static bool g_counting;
static uint64_t g_regions;  /* closed regions, skipped ones included */
static uint64_t g_count[CLASS_COUNT], g_regs[CLASS_COUNT], g_taken, g_fp_dependent;
static uint64_t g_region_insns, g_min = UINT64_MAX, g_max;
static const Insn* g_prev;

static bool starts(const char* s, const char* p) { return strncmp(s, p, strlen(p)) == 0; }

/* Registers in a "{r4, r5, lr}" or "{d8-d12}" list; a d register is two words. */
static unsigned count_regs(const char* text) {
  const char* open = strchr(text, '{');
  if (open == NULL) return 1;
  unsigned n = 0;
  for (const char* p = open + 1; *p != '\0' && *p != '}';) {
    while (*p == ' ' || *p == ',') ++p;
    const char kind = *p;
    const long first = strtol(p + 1, (char**)&p, 10);
    long last = first;
    if (*p == '-') last = strtol(p + 2, (char**)&p, 10);
    const unsigned span = (unsigned)(last - first + 1);
    n += kind == 'd' ? 2 * span : span;
    while (*p != '\0' && *p != ',' && *p != '}') ++p;
  }
  return n == 0 ? 1 : n;
}

static void classify(const char* d, Insn* in) {
  /* Mnemonic = first word, lower case, condition and width suffixes included. */
  in->regs = 1;
  in->writes_pc = strstr(d, "pc}") != NULL || (starts(d, "ldr") && strstr(d, "pc,") == d + 4);
  if (d[0] == 'v') {
    if (starts(d, "vadd") || starts(d, "vsub") || starts(d, "vabs") || starts(d, "vneg")) in->cls = FP_ADD;
    else if (starts(d, "vmul") || starts(d, "vnmul")) in->cls = FP_MUL;
    else if (starts(d, "vfma") || starts(d, "vfms") || starts(d, "vfnm") || starts(d, "vmla") ||
             starts(d, "vmls") || starts(d, "vnml")) in->cls = FP_FMA;
    else if (starts(d, "vdiv")) in->cls = FP_DIV;
    else if (starts(d, "vsqrt")) in->cls = FP_SQRT;
    else if (starts(d, "vcmp")) in->cls = FP_CMP;
    else if (starts(d, "vldr")) in->cls = FP_LOAD;
    else if (starts(d, "vstr")) in->cls = FP_STORE;
    else if (starts(d, "vldm") || starts(d, "vpop")) { in->cls = FP_LOAD_MULTI; in->regs = (uint8_t)count_regs(d); }
    else if (starts(d, "vstm") || starts(d, "vpush")) { in->cls = FP_STORE_MULTI; in->regs = (uint8_t)count_regs(d); }
    else in->cls = FP_MOVE;
    return;
  }
  if (starts(d, "it")) in->cls = IT;
  else if (starts(d, "ldm") || starts(d, "pop")) { in->cls = LOAD_MULTI; in->regs = (uint8_t)count_regs(d); }
  else if (starts(d, "stm") || starts(d, "push")) { in->cls = STORE_MULTI; in->regs = (uint8_t)count_regs(d); }
  else if (starts(d, "ldr")) in->cls = LOAD;
  else if (starts(d, "str")) in->cls = STORE;
  else if (starts(d, "sdiv") || starts(d, "udiv")) in->cls = DIV;
  else if (starts(d, "mla") || starts(d, "mls")) in->cls = MAC;
  else if (starts(d, "mul") || starts(d, "umull") || starts(d, "smull") || starts(d, "umlal") || starts(d, "smlal"))
    in->cls = MUL;
  else if (d[0] == 'b' && !starts(d, "bic") && !starts(d, "bfi") && !starts(d, "bfc") && !starts(d, "bkpt"))
    in->cls = BRANCH;
  else if (starts(d, "cbz") || starts(d, "cbnz") || starts(d, "tbb") || starts(d, "tbh")) in->cls = BRANCH;
  else in->cls = ALU;
}

static bool is_fp_arith(int c) { return c >= FP_ADD && c <= FP_SQRT; }

/* Does `operands` name register `reg` (a whole word: s1 is not s15)? */
static bool names(const char* operands, const char* reg) {
  const size_t n = strlen(reg);
  if (n == 0) return false;
  for (const char* p = strstr(operands, reg); p != NULL; p = strstr(p + 1, reg)) {
    const bool start = p == operands || !((p[-1] >= 'a' && p[-1] <= 'z') || (p[-1] >= '0' && p[-1] <= '9'));
    const bool end = !(p[n] >= '0' && p[n] <= '9');
    if (start && end) return true;
  }
  return false;
}

static void on_exec(unsigned int vcpu, void* udata) {
  (void)vcpu;
  const Insn* in = udata;
  if (in->marker) {
    if (g_counting) {
      if (g_regions >= g_skip) {
        if (g_region_insns < g_min) g_min = g_region_insns;
        if (g_region_insns > g_max) g_max = g_region_insns;
      }
      ++g_regions;
    }
    g_counting = !g_counting;
    g_region_insns = 0;
    g_prev = NULL;
  }
  if (!g_counting || g_regions < g_skip) return;
  /* The previous instruction branched if this one is not the next in memory. */
  if (g_prev != NULL && (g_prev->cls == BRANCH || g_prev->writes_pc) && in->vaddr != g_prev->vaddr + g_prev->size)
    ++g_taken;
  if (g_prev != NULL && is_fp_arith(g_prev->cls) && names(in->operands, g_prev->dest)) ++g_fp_dependent;
  ++g_count[in->cls];
  g_regs[in->cls] += in->regs;
  ++g_region_insns;
  g_prev = in;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    Insn* in = calloc(1, sizeof *in); /* lives as long as the translation: never freed */
    if (in == NULL) abort();
    in->vaddr = qemu_plugin_insn_vaddr(insn);
    in->size = (uint32_t)qemu_plugin_insn_size(insn);
    in->marker = (in->vaddr | 1u) == (g_marker | 1u);
    char* text = qemu_plugin_insn_disas(insn);
    const char* d = text != NULL ? text : "";
    classify(d, in);
    const char* ops = strchr(d, ' ');
    if (ops != NULL) {
      while (*ops == ' ') ++ops;
      snprintf(in->operands, sizeof in->operands, "%s", ops);
      if (is_fp_arith(in->cls)) sscanf(ops, "%7[a-z0-9]", in->dest);
    }
    free(text);
    qemu_plugin_register_vcpu_insn_exec_cb(insn, on_exec, QEMU_PLUGIN_CB_NO_REGS, in);
  }
}

static void on_quit(qemu_plugin_id_t id, void* udata) {
  (void)id;
  (void)udata;
  char line[256];
  const uint64_t regions = g_regions > g_skip ? g_regions - g_skip : 0;
  snprintf(line, sizeof line, "insn_mix: %" PRIu64 " regions, instructions min %" PRIu64 " max %" PRIu64 "\n", regions,
           regions ? g_min : 0, g_max);
  qemu_plugin_outs(line);
  if (regions == 0) return;
  double total = 0, low = 0, high = 0;
  qemu_plugin_outs("insn_mix: class                          insns/region   cycles low   cycles high\n");
  for (int c = 0; c < CLASS_COUNT; ++c) {
    const bool multi = c == LOAD_MULTI || c == STORE_MULTI || c == FP_LOAD_MULTI || c == FP_STORE_MULTI;
    const double count = (double)g_count[c] / (double)regions;
    const double extra = multi ? (double)g_regs[c] / (double)regions : 0; /* the N of 1 + N */
    const double lo = count * kLow[c] + extra, hi = count * kHigh[c] + extra;
    total += count;
    low += lo;
    high += hi;
    snprintf(line, sizeof line, "insn_mix: %-30s %12.1f %12.1f %13.1f\n", kName[c], count, lo, hi);
    qemu_plugin_outs(line);
  }
  const double taken = (double)g_taken / (double)regions;
  low += taken * 1;  /* pipeline refill P = 1 .. 3 per taken branch */
  high += taken * 3;
  snprintf(line, sizeof line, "insn_mix: %-30s %12.1f %12.1f %13.1f\n", "taken branches (+P)", taken, taken, 3 * taken);
  qemu_plugin_outs(line);
  const double dependent = (double)g_fp_dependent / (double)regions;
  high += dependent;
  snprintf(line, sizeof line, "insn_mix: %-30s %12.1f %12.1f %13.1f\n", "FP result used next (+1)", dependent, 0.0,
           dependent);
  qemu_plugin_outs(line);
  snprintf(line, sizeof line, "insn_mix: %-30s %12.1f %12.1f %13.1f\n", "total per region", total, low, high);
  qemu_plugin_outs(line);
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "marker=", 7) == 0) g_marker = strtoull(argv[i] + 7, NULL, 0);
    else if (strncmp(argv[i], "skip=", 5) == 0) g_skip = strtoull(argv[i] + 5, NULL, 0);
    else {
      fprintf(stderr, "insn_mix: unknown argument %s (marker=ADDR, skip=N)\n", argv[i]);
      return -1;
    }
  }
  if (g_marker == 0) {
    fprintf(stderr, "insn_mix: marker=ADDR is required\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_quit, NULL);
  return 0;
}
