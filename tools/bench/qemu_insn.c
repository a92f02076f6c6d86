// A QEMU TCG plugin that counts the guest instructions a user-mode program executes and
// prints the total at exit ("insns: N" on stderr): the aarch64 figures of
// tools/bench/count-instructions-arm.sh. Debian ships qemu-user with plugin support but
// neither plugins nor the plugin header, so the few declarations of QEMU's stable plugin
// API (version 1, QEMU 6 and 7) that this file uses are spelled out here.
//   cc -shared -fPIC -O2 -o libinsn.so qemu_insn.c
//   qemu-aarch64 -plugin ./libinsn.so PROGRAM ARGS...
// Each translated block adds its instruction count to one counter every time it runs
// (an inline add, no callback), so the count is exact for a single-threaded program and
// costs little speed.
//   qemu-aarch64 -plugin ./libinsn.so,symbols=on PROGRAM ARGS...
// also adds each block's count to a counter of the symbol its first instruction lies in
// (the program's own symbol table; blocks in shared libraries or without a symbol count
// under "?") and prints "sym: COUNT NAME" per symbol at exit: an exact per-function
// profile (blocks end at branches, so a block rarely runs on into the next function).
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
typedef struct qemu_info_t qemu_info_t;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };

extern void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
						  void (*cb)(qemu_plugin_id_t, struct qemu_plugin_tb *));
extern void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op,
						     void *ptr, uint64_t imm);
extern size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn;
extern struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
extern const char *qemu_plugin_insn_symbol(const struct qemu_plugin_insn *insn);
extern void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, void (*cb)(qemu_plugin_id_t, void *),
					   void *userdata);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

static uint64_t insns;

// Per-symbol counters: an open-addressed table keyed by the symbol string's address (QEMU
// returns the same static string for every instruction of a symbol). Made once per symbol
// at translation, never freed (the counters must outlive every block that adds to them).
struct SymCount {
	const char *name;
	uint64_t count;
};
enum { kSymSlots = 1 << 16 };
static struct SymCount *syms;
static int perSymbol;

static uint64_t *symCounter(const char *name)
{
	if (!name)
		name = "?";
	size_t h = ((uintptr_t)name >> 3) * 0x9E3779B97F4A7C15u >> 48;
	for (size_t probe = 0; probe < kSymSlots; ++probe, h = (h + 1) & (kSymSlots - 1)) {
		if (syms[h].name == name)
			return &syms[h].count;
		if (!syms[h].name) {
			syms[h].name = name;
			return &syms[h].count;
		}
	}
	return &insns;  // table full: not reached for one program's symbols
}

static void onTranslate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
	(void)id;
	const size_t n = qemu_plugin_tb_n_insns(tb);
	qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &insns, n);
	if (perSymbol && n > 0)
		qemu_plugin_register_vcpu_tb_exec_inline(
		    tb, QEMU_PLUGIN_INLINE_ADD_U64, symCounter(qemu_plugin_insn_symbol(qemu_plugin_tb_get_insn(tb, 0))), n);
}

static void onExit(qemu_plugin_id_t id, void *userdata)
{
	(void)id;
	(void)userdata;
	fprintf(stderr, "insns: %" PRIu64 "\n", insns);
	if (perSymbol)
		for (size_t i = 0; i < kSymSlots; ++i)
			if (syms[i].name && syms[i].count)
				fprintf(stderr, "sym: %" PRIu64 " %s\n", syms[i].count, syms[i].name);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
							      int argc, char **argv)
{
	(void)info;
	for (int i = 0; i < argc; ++i)
		if (strcmp(argv[i], "symbols=on") == 0)
			perSymbol = 1;
	if (perSymbol && !(syms = calloc(kSymSlots, sizeof *syms)))
		return 1;
	qemu_plugin_register_vcpu_tb_trans_cb(id, onTranslate);
	qemu_plugin_register_atexit_cb(id, onExit, NULL);
	return 0;
}
