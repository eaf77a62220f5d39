/* A QEMU TCG plugin counting the guest instructions executed (qemu-system-* -plugin ./insn_count.so,...).
 *
 * Debian ships neither the plugins nor qemu-plugin.h, so the few API functions used are declared here
 * (QEMU plugin API, stable since version 2). Arguments:
 *   mark=ADDR  also report the count each time the instruction at ADDR runs (the images' `gotcha_stage`
 *              function, called at each pipeline boundary), as "insns mark N COUNT".
 *   profile=1  also print, at exit, instructions per translation block start address ("insns tb ADDR
 *              COUNT", unsorted), which ports/run-images maps to function names, and each block's
 *              length ("insns size ADDR N": COUNT / N is how often it ran).
 *   from=M, to=N  profile only while the marks seen so far number M to N - 1 (one stage or tick).
 * At exit: "insns total COUNT". Counting is per translation block when it starts, so an exception
 * leaving a block early overcounts by at most a block; the figure is deterministic run to run. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS = 0 };

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
                                           void (*cb)(qemu_plugin_id_t, struct qemu_plugin_tb *));
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb *tb, void (*cb)(unsigned int, void *),
                                          enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn, void (*cb)(unsigned int, void *),
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, void (*cb)(qemu_plugin_id_t, void *), void *userdata);
void qemu_plugin_outs(const char *string);

__attribute__((visibility("default"))) int qemu_plugin_version = 2;

/* One vCPU in these machines, and TCG runs it on one thread: plain counters suffice. */
static uint64_t executed;
static uint64_t mark_addr = UINT64_MAX;
static unsigned marks;
static int profile;
static unsigned profile_from, profile_to = ~0u;

/* Profile: one slot per translated block (the user data of its callback), in a fixed pool. */
struct block { uint64_t vaddr; uint64_t n; uint64_t executed; };
#define MAX_BLOCKS 65536
static struct block blocks[MAX_BLOCKS];
static size_t n_blocks;

static void on_tb_profiled(unsigned int vcpu, void *b) {
    struct block *blk = b;
    (void)vcpu;
    executed += blk->n;
    if (marks >= profile_from && marks < profile_to)
        blk->executed += blk->n;
}

static void on_tb(unsigned int vcpu, void *n) {
    (void)vcpu;
    executed += (uintptr_t)n;
}

static void on_mark(unsigned int vcpu, void *unused) {
    char line[64];
    (void)vcpu;
    (void)unused;
    snprintf(line, sizeof line, "insns mark %u %llu\n", marks++, (unsigned long long)executed);
    qemu_plugin_outs(line);
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
    size_t n = qemu_plugin_tb_n_insns(tb);
    (void)id;
    if (profile && n > 0 && n_blocks < MAX_BLOCKS) {
        struct block *blk = &blocks[n_blocks++];
        blk->vaddr = qemu_plugin_insn_vaddr(qemu_plugin_tb_get_insn(tb, 0));
        blk->n = n;
        qemu_plugin_register_vcpu_tb_exec_cb(tb, on_tb_profiled, QEMU_PLUGIN_CB_NO_REGS, blk);
    } else {
        qemu_plugin_register_vcpu_tb_exec_cb(tb, on_tb, QEMU_PLUGIN_CB_NO_REGS, (void *)(uintptr_t)n);
    }
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        if (qemu_plugin_insn_vaddr(insn) == mark_addr)
            qemu_plugin_register_vcpu_insn_exec_cb(insn, on_mark, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
}

static void at_exit(qemu_plugin_id_t id, void *unused) {
    char line[64];
    (void)id;
    (void)unused;
    for (size_t i = 0; i < n_blocks; i++)
        if (blocks[i].executed) {
            snprintf(line, sizeof line, "insns tb 0x%llx %llu\n", (unsigned long long)blocks[i].vaddr,
                     (unsigned long long)blocks[i].executed);
            qemu_plugin_outs(line);
            snprintf(line, sizeof line, "insns size 0x%llx %llu\n", (unsigned long long)blocks[i].vaddr,
                     (unsigned long long)blocks[i].n);
            qemu_plugin_outs(line);
        }
    snprintf(line, sizeof line, "insns total %llu\n", (unsigned long long)executed);
    qemu_plugin_outs(line);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                                                int argc, char **argv) {
    (void)info;
    for (int i = 0; i < argc; i++)
        if (strncmp(argv[i], "mark=", 5) == 0)
            mark_addr = strtoull(argv[i] + 5, NULL, 0);
        else if (strcmp(argv[i], "profile=1") == 0)
            profile = 1;
        else if (strncmp(argv[i], "from=", 5) == 0)
            profile_from = (unsigned)strtoul(argv[i] + 5, NULL, 0);
        else if (strncmp(argv[i], "to=", 3) == 0)
            profile_to = (unsigned)strtoul(argv[i] + 3, NULL, 0);
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}
