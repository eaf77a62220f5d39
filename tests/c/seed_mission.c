/*
 * The seed mission from C, through libgotcha.a: a small functional layer (the devices of
 * hosted/src/sim.rs on an open 7x7 grid: 10 s and 1 battery unit per grid step, PTU (|dpan|+|dtilt|)/20 s,
 * picture 2 s, communication 5 s) and the rover's external functions. Authentication is on, as in flight:
 * the controller is provisioned with key 1 of the laboratory's key file domains/rover/keys/lab.keys, a
 * file sealed with a CRC only is rejected at tick 0, and the E4 goals file authenticated with key 1,
 * domains/rover/tc/e4-goals-authenticated.tc, is uplinked at tick 1; one-second ticks until telemetry says both goals
 * (G1 f1 at w4-5, hard; G2 f2 at w5-2, soft) are achieved, or MAX_TICKS, with an NVM buffer for reset
 * recovery (a first start: a cold start, then a checkpoint after the ticks). Every telemetry line comes
 * as a space packet too, checked against it. Also checks the caller errors of the ABI. Exits 0 only if
 * everything held.
 *
 * C99, built with -Wall -Wextra -Werror under AddressSanitizer and UBSan by tests/c/run:
 *   seed_mission DOMAINS_DIR       (DOMAINS_DIR = domains/rover)
 */
#include "gotcha.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The header's storage is the size it says, and the library agrees (checked again at run time). */
typedef char gotcha_mem_size_matches[(sizeof(struct gotcha_mem) == GOTCHA_MEM_SIZE) ? 1 : -1];

#define MAX_TICKS 300
#define BUDGET 16
#define TICK_US 1000000LL

static int failures;

#define CHECK(cond)                                                              \
    do {                                                                         \
        if (!(cond)) {                                                           \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                          \
        }                                                                        \
    } while (0)

#define CHECK_RESULT(call, want)                                                       \
    do {                                                                               \
        gotcha_result got_ = (call);                                                   \
        if (got_ != (want)) {                                                          \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s\n", __FILE__, __LINE__, #call, \
                    gotcha_result_name(got_), gotcha_result_name(want));               \
            failures++;                                                                \
        }                                                                              \
    } while (0)

/* ---- The functional layer ---------------------------------------------------------------------- */

enum { ROBOT_BASE, PTU, CAMERA, COMMUNICATION, DEVICES };
static const char *const timelines[DEVICES] = {"RobotBase", "PTU", "Camera", "Communication"};

struct device {
    int running;
    long long end_us;
    int target_x, target_y; /* where the base or the PTU ends up */
};

static struct {
    struct device dev[DEVICES];
    int x, y;       /* the base's cell */
    int pan, tilt;  /* the PTU's heading */
    int battery;
    int commands;
    char sent[4][16]; /* files sent to ground */
    int nsent;
} rover = {.battery = 100};

/* "w4-5" or "h35-45" -> 4, 5 */
static int cell(const char *name, int *a, int *b) {
    char kind;
    return sscanf(name, "%c%d-%d", &kind, a, b) == 3;
}

/* The first argument of "GoingTo(w4-5)", into arg. */
static int first_arg(const char *value, char *arg, size_t len) {
    const char *open = strchr(value, '(');
    size_t n = 0;
    if (!open) return 0;
    for (open++; *open && *open != ',' && *open != ')' && n + 1 < len; open++) arg[n++] = *open;
    arg[n] = '\0';
    return n > 0;
}

static int manhattan(int a, int b, int c, int d) { return abs(a - c) + abs(b - d); }

static int device_of(const char *timeline) {
    int i;
    for (i = 0; i < DEVICES; i++)
        if (strcmp(timelines[i], timeline) == 0) return i;
    return -1;
}

uint32_t gotcha_platform_command(const char *timeline, const char *value, int64_t now_us) {
    int d = device_of(timeline), a = 0, b = 0;
    long long seconds = 0;
    char arg[16];
    struct device *dev;
    rover.commands++;
    if (d < 0) return GOTCHA_COMMAND_UNKNOWN;
    dev = &rover.dev[d];
    if (strcmp(value, "Stop") == 0) {
        dev->running = 0;
        return GOTCHA_COMMAND_ACCEPTED;
    }
    if (dev->running) return GOTCHA_COMMAND_BUSY;
    if (d == ROBOT_BASE && strncmp(value, "GoingTo(", 8) == 0) {
        if (!first_arg(value, arg, sizeof arg) || !cell(arg, &a, &b) || a < 0 || a > 6 || b < 0 || b > 6)
            return GOTCHA_COMMAND_UNKNOWN;
        seconds = 10LL * manhattan(rover.x, rover.y, a, b);
        rover.battery -= manhattan(rover.x, rover.y, a, b);
    } else if (d == PTU && strncmp(value, "PointingTo(", 11) == 0) {
        if (!first_arg(value, arg, sizeof arg) || !cell(arg, &a, &b)) return GOTCHA_COMMAND_UNKNOWN;
        seconds = manhattan(rover.pan, rover.tilt, a, b) / 20;
    } else if (d == CAMERA && strncmp(value, "TakingPicture(", 14) == 0) {
        seconds = 2;
    } else if (d == COMMUNICATION && strncmp(value, "Communicating(", 14) == 0) {
        seconds = 5;
        if (rover.nsent < 4 && first_arg(value, arg, sizeof arg)) strcpy(rover.sent[rover.nsent++], arg);
    } else {
        return GOTCHA_COMMAND_UNKNOWN;
    }
    dev->running = 1;
    dev->end_us = now_us + seconds * TICK_US;
    dev->target_x = a;
    dev->target_y = b;
    return GOTCHA_COMMAND_ACCEPTED;
}

/* Reports every activity that has ended by now_us, as the functional layer does between ticks. */
static void report(struct gotcha_mem *mem, long long now_us) {
    int d;
    char value[32];
    for (d = 0; d < DEVICES; d++) {
        struct device *dev = &rover.dev[d];
        if (!dev->running || dev->end_us > now_us) continue;
        dev->running = 0;
        if (d == ROBOT_BASE) {
            rover.x = dev->target_x;
            rover.y = dev->target_y;
            snprintf(value, sizeof value, "At(w%d-%d)", rover.x, rover.y);
        } else if (d == PTU) {
            rover.pan = dev->target_x;
            rover.tilt = dev->target_y;
            snprintf(value, sizeof value, "At(h%d-%d)", rover.pan, rover.tilt);
        } else {
            strcpy(value, "Idle");
        }
        CHECK_RESULT(gotcha_observe(mem, timelines[d], value), GOTCHA_RESULT_OK);
    }
}

/* The path planner and PTU model of the open grid. */
bool gotcha_platform_evaluate(const char *name, const char *const *args, size_t nargs, int64_t *value) {
    int a, b, c, d, v;
    if (nargs < 2 || !cell(args[0], &a, &b) || !cell(args[1], &c, &d)) return false;
    if (a == c && b == d) return false;
    if (strcmp(name, "connected") == 0)
        v = 1;
    else if (strcmp(name, "pathplanner_time") == 0)
        v = 10 * manhattan(a, b, c, d);
    else if (strcmp(name, "pathplanner_battery") == 0)
        v = manhattan(a, b, c, d);
    else if (strcmp(name, "ptu_time") == 0)
        v = manhattan(a, b, c, d) / 20;
    else
        return false;
    *value = (int64_t)v * 1000000;
    return true;
}

/* ---- Telemetry ---------------------------------------------------------------------------------- */

static struct {
    int g1, g2; /* goal ids, once posted */
    int g1_achieved, g2_achieved;
    int tc_accepted, load_errors, lines;
    int rejected_unauthenticated; /* TcRejected with reason Unauthenticated */
    int cold_starts, restored; /* reset recovery, told during gotcha_load */
    char cold_reason[16];
    int packets, bad_packets;
    /* The last line, which its packet follows. */
    uint32_t tick;
    uint16_t id;
    char line[GOTCHA_TELEMETRY_LINE];
} seen;

/* The integer after `"key":` in json, or -1. */
static int json_int(const char *json, const char *key) {
    char pattern[32];
    const char *at;
    snprintf(pattern, sizeof pattern, "\"%s\":", key);
    at = strstr(json, pattern);
    return at ? atoi(at + strlen(pattern)) : -1;
}

void gotcha_platform_telemetry(uint32_t tick, uint16_t id, const char *json) {
    int goal = json_int(json, "goal");
    seen.lines++;
    printf("%5u %3u %s\n", (unsigned)tick, (unsigned)id, json);
    if (json[0] != '{' || json[strlen(json) - 1] != '}') failures++;
    if (strstr(json, "\"event\":\"GoalPosted\"") && strstr(json, "\"timeline\":\"Mission\"")) {
        if (strstr(json, "\"value\":\"Communicating(f1, w4-5, h35-45)\"")) seen.g1 = goal;
        if (strstr(json, "\"value\":\"Communicating(f2, w5-2, h55-45)\"")) seen.g2 = goal;
    }
    if (strstr(json, "\"event\":\"GoalFeedback\"") && strstr(json, "\"feedback\":\"Achieved\"")) {
        if (goal == seen.g1 && goal > 0) seen.g1_achieved = 1;
        if (goal == seen.g2 && goal > 0) seen.g2_achieved = 1;
    }
    if (strstr(json, "\"event\":\"TcAccepted\"")) seen.tc_accepted++;
    if (strstr(json, "\"event\":\"TcRejected\"") && strstr(json, "\"reason\":\"Unauthenticated\""))
        seen.rejected_unauthenticated++;
    if (strstr(json, "\"event\":\"Restored\"")) seen.restored++;
    if (strstr(json, "\"event\":\"ColdStart\"")) {
        const char *reason = strstr(json, "\"reason\":\"");
        seen.cold_starts++;
        if (reason) sscanf(reason + 10, "%15[^\"]", seen.cold_reason);
    }
    if (id == GOTCHA_EVENT_LOAD_ERROR) seen.load_errors++;
    seen.tick = tick;
    seen.id = id;
    snprintf(seen.line, sizeof seen.line, "%s", json);
}

static uint32_t be32(const uint8_t *b) {
    return (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | b[3];
}

/* The line's packet (core/src/agent/pus.rs): TM, APID 100, unsegmented, counted from 0 at the load; its
 * length field, PUS-C, service 1 for a file's verdict and its telecommands' execution, 5 for the rest, the line's tick in seconds, and
 * the line last before the CRC. */
void gotcha_platform_packet(const uint8_t *bytes, size_t len) {
    size_t line = strlen(seen.line);
    unsigned sequence = (unsigned)((bytes[2] & 0x3F) << 8 | bytes[3]);
    int service = (seen.id == 13 || seen.id == 14 || (seen.id >= 22 && seen.id <= 24)) ? 1 : 5;
    int ok = len <= GOTCHA_MAX_PACKET && len >= 21 + line && bytes[0] == 0x08 && bytes[1] == 0x64 &&
             bytes[2] >> 6 == 3 && sequence == (unsigned)seen.packets && (size_t)(bytes[4] << 8 | bytes[5]) + 7 == len &&
             bytes[6] == 0x20 && bytes[7] == service && be32(bytes + 13) == seen.tick &&
             memcmp(bytes + len - 2 - line, seen.line, line) == 0;
    if (!ok) {
        fprintf(stderr, "packet %d (%u bytes) does not match its line %s\n", seen.packets, (unsigned)len, seen.line);
        seen.bad_packets++;
    }
    seen.packets++;
}

void gotcha_platform_panic(const char *message, size_t len) {
    fprintf(stderr, "gotcha panic (%u bytes): %s\n", (unsigned)len, message);
    abort();
}

/* ---- Files -------------------------------------------------------------------------------------- */

static char *read_file(const char *dir, const char *name, size_t *len) {
    char path[512];
    FILE *f;
    char *text;
    long n;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        exit(2);
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = malloc((size_t)n + 1);
    if (!text || fread(text, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "cannot read %s\n", path);
        exit(2);
    }
    fclose(f);
    text[n] = '\0';
    *len = (size_t)n;
    return text;
}

/* Key `id` of a key file's text (`KEY ID SECRET` lines, SECRET 64 hexadecimal digits). */
static struct gotcha_key key_of(const char *keys, int id) {
    struct gotcha_key key;
    char prefix[16];
    const char *line = keys;
    unsigned byte;
    int i, n = snprintf(prefix, sizeof prefix, "KEY %d ", id);
    memset(&key, 0, sizeof key);
    while (line && strncmp(line, prefix, (size_t)n) != 0) {
        line = strchr(line, '\n');
        if (line) line++;
    }
    if (!line) {
        fprintf(stderr, "no key %d in the key file\n", id);
        exit(2);
    }
    for (i = 0; i < 32; i++) {
        if (sscanf(line + n + 2 * i, "%2x", &byte) != 1) {
            fprintf(stderr, "key %d: the secret is not 64 hexadecimal digits\n", id);
            exit(2);
        }
        key.secret[i] = (uint8_t)byte;
    }
    key.id = (uint16_t)id;
    return key;
}

static struct gotcha_text text_of(const char *text, size_t len) {
    struct gotcha_text t;
    t.ptr = (const uint8_t *)text;
    t.len = len;
    return t;
}

/* The controller: in .bss, never moved, used by this thread only. */
static struct gotcha_mem mem;
static struct gotcha_mem never_initialised;
/* The checkpoint's memory: on board, memory kept across processor resets (here .bss, zero: a first start). */
static uint8_t nvm[GOTCHA_CHECKPOINT_SIZE];

static int all_zero(const uint8_t *bytes, size_t len) {
    size_t i;
    for (i = 0; i < len; i++)
        if (bytes[i]) return 0;
    return 1;
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : "domains/rover";
    size_t len[5];
    char *pddl = read_file(dir, "domain.pddl", &len[0]);
    char *mapping = read_file(dir, "timelines.txt", &len[1]);
    char *model = read_file(dir, "reactor.txt", &len[2]);
    char *initial = read_file(dir, "initial.pddl", &len[3]);
    char *goals = read_file(dir, "tc/e4-goals-authenticated.tc", &len[4]);
    size_t crc_len, keys_len;
    char *crc_only = read_file(dir, "tc/e4-goals.tc", &crc_len);
    char *keys = read_file(dir, "keys/lab.keys", &keys_len);
    struct gotcha_key key = key_of(keys, 1);
    struct gotcha_domain domain;
    struct gotcha_config config = {.tick_us = TICK_US,
                                   .level = 4,
                                   .validate = true,
                                   .nvm = nvm,
                                   .nvm_len = sizeof nvm,
                                   .now_tick = 0,
                                   .keys = &key,
                                   .keys_len = 1,
                                   .accept_unauthenticated = false};
    int tick, d;
    uint16_t id = 0;

    domain.pddl = text_of(pddl, len[0]);
    domain.timelines = text_of(mapping, len[1]);
    domain.reactor = text_of(model, len[2]);
    domain.initial = text_of(initial, len[3]);

    /* The library and the header agree on the memory. */
    CHECK(gotcha_mem_size() == GOTCHA_MEM_SIZE);
    CHECK(gotcha_mem_align() == GOTCHA_MEM_ALIGN);

    /* Caller errors: nothing is touched. */
    CHECK_RESULT(gotcha_init(NULL, sizeof mem), GOTCHA_RESULT_NULL_POINTER);
    CHECK_RESULT(gotcha_init(&mem, sizeof mem - 1), GOTCHA_RESULT_BUFFER_TOO_SMALL);
    CHECK_RESULT(gotcha_init((char *)&mem + 8, sizeof mem - 16), GOTCHA_RESULT_MISALIGNED);
    CHECK_RESULT(gotcha_tick(&never_initialised, BUDGET), GOTCHA_RESULT_NOT_INITIALISED);
    CHECK_RESULT(gotcha_tick(NULL, BUDGET), GOTCHA_RESULT_NULL_POINTER);

    CHECK_RESULT(gotcha_init(&mem, sizeof mem), GOTCHA_RESULT_OK);
    CHECK_RESULT(gotcha_tick(&mem, BUDGET), GOTCHA_RESULT_NOT_LOADED);
    {
        /* A domain with a syntax error: reported with its position, and the load may be retried. */
        static const char broken[] = "(define (domain d) (:predicates (p)) (:action a :effect (q)))";
        struct gotcha_domain bad = domain;
        bad.pddl = text_of(broken, sizeof broken - 1);
        CHECK_RESULT(gotcha_load(&mem, &bad, &config), GOTCHA_RESULT_BAD_DOMAIN);
        CHECK(seen.load_errors == 1);
        config.level = 7;
        CHECK_RESULT(gotcha_load(&mem, &domain, &config), GOTCHA_RESULT_BAD_CONFIG);
        config.level = 4;
    }
    CHECK_RESULT(gotcha_load(&mem, &domain, &config), GOTCHA_RESULT_OK);
    /* The recovery's line came during the load: nothing to restore on a first start. */
    printf("reset recovery: %s%s\n", seen.restored ? "restored" : seen.cold_starts ? "cold start, " : "not told",
           seen.cold_reason);
    CHECK(seen.cold_starts == 1 && seen.restored == 0 && strcmp(seen.cold_reason, "Empty") == 0);
    CHECK_RESULT(gotcha_load(&mem, &domain, &config), GOTCHA_RESULT_ALREADY_LOADED);
    CHECK_RESULT(gotcha_observe(&mem, "Nowhere", "Idle"), GOTCHA_RESULT_UNKNOWN_TIMELINE);
    CHECK_RESULT(gotcha_observe(&mem, "RobotBase", "At(w0-0"), GOTCHA_RESULT_BAD_VALUE);
    CHECK_RESULT(gotcha_post_goal(&mem, "Nowhere", "Idle", 10, -1, &id), GOTCHA_RESULT_UNKNOWN_TIMELINE);

    /* Where everything is at the start. */
    CHECK_RESULT(gotcha_observe(&mem, "RobotBase", "At(w0-0)"), GOTCHA_RESULT_OK);
    CHECK_RESULT(gotcha_observe(&mem, "PTU", "At(h0-0)"), GOTCHA_RESULT_OK);
    CHECK_RESULT(gotcha_observe(&mem, "Camera", "Idle"), GOTCHA_RESULT_OK);
    CHECK_RESULT(gotcha_observe(&mem, "Communication", "Idle"), GOTCHA_RESULT_OK);

    /* The key is copied at load: the caller's copy may go. */
    memset(&key, 0, sizeof key);
    /* A file anyone could write (a CRC, no MAC) commands nothing. */
    CHECK_RESULT(gotcha_uplink(&mem, (const uint8_t *)crc_only, crc_len), GOTCHA_RESULT_OK);
    CHECK_RESULT(gotcha_tick(&mem, BUDGET), GOTCHA_RESULT_TC_REJECTED);
    report(&mem, TICK_US);
    CHECK(seen.rejected_unauthenticated == 1);
    /* The seed mission's goals, authenticated and uplinked as ground would. */
    CHECK_RESULT(gotcha_uplink(&mem, (const uint8_t *)goals, len[4]), GOTCHA_RESULT_OK);
    CHECK_RESULT(gotcha_uplink(&mem, (const uint8_t *)goals, len[4]), GOTCHA_RESULT_MAILBOX_FULL);

    /* Tick 0 was the rejected file's. */
    for (tick = 1; tick < MAX_TICKS && !(seen.g1_achieved && seen.g2_achieved); tick++) {
        gotcha_result r = gotcha_tick(&mem, BUDGET);
        if (r != GOTCHA_RESULT_OK && r != GOTCHA_RESULT_LATENCY_EXCEEDED) {
            fprintf(stderr, "tick %d: %s\n", tick, gotcha_result_name(r));
            failures++;
        }
        report(&mem, (long long)(tick + 1) * TICK_US);
    }

    printf("\nseed mission from C: %d ticks, %d commands, %d telemetry lines, %d space packets\n", tick, rover.commands,
           seen.lines, seen.packets);
    printf("G1 (goal %d) %s, G2 (goal %d) %s; rover at w%d-%d, PTU at h%d-%d, battery %d; sent:", seen.g1,
           seen.g1_achieved ? "achieved" : "NOT achieved", seen.g2, seen.g2_achieved ? "achieved" : "NOT achieved",
           rover.x, rover.y, rover.pan, rover.tilt, rover.battery);
    for (d = 0; d < rover.nsent; d++) printf(" %s", rover.sent[d]);
    printf("\n");
    CHECK(seen.tc_accepted == 1);
    CHECK(seen.packets == seen.lines - seen.load_errors && seen.bad_packets == 0);
    CHECK(seen.g1 > 0 && seen.g2 > 0);
    CHECK(seen.g1_achieved && seen.g2_achieved);
    CHECK(rover.nsent == 2);
    CHECK(rover.battery < 100);
    CHECK(!all_zero(nvm, sizeof nvm)); /* checkpoints were written */

    free(pddl);
    free(mapping);
    free(model);
    free(initial);
    free(goals);
    free(crc_only);
    free(keys);
    printf("%s\n", failures == 0 ? "ok" : "FAILED");
    return failures == 0 ? 0 : 1;
}
