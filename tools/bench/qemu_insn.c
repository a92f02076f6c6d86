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
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
typedef struct qemu_info_t qemu_info_t;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };

extern void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
						  void (*cb)(qemu_plugin_id_t, struct qemu_plugin_tb *));
extern void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op,
						     void *ptr, uint64_t imm);
extern size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
extern void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, void (*cb)(qemu_plugin_id_t, void *),
					   void *userdata);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

static uint64_t insns;

static void onTranslate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
	(void)id;
	qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &insns,
						 qemu_plugin_tb_n_insns(tb));
}

static void onExit(qemu_plugin_id_t id, void *userdata)
{
	(void)id;
	(void)userdata;
	fprintf(stderr, "insns: %" PRIu64 "\n", insns);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
							      int argc, char **argv)
{
	(void)info;
	(void)argc;
	(void)argv;
	qemu_plugin_register_vcpu_tb_trans_cb(id, onTranslate);
	qemu_plugin_register_atexit_cb(id, onExit, NULL);
	return 0;
}
