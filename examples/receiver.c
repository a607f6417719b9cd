/* Reference receiver for sacpid's wire format on a microcontroller or a robot's own
 * computer: one JSON line per message, `{"seq":N,"t":S,"v":V,"w":W,...}` or
 * `{"seq":N,"t":S,"stop":true,...}`. Reads lines from stdin (a serial line or `nc -ul PORT`),
 * drives the motors, and stops on a stop, a bad line, or 300 ms without a message.
 * Build: cc -O2 -o receiver examples/receiver.c   Test: sacpid drive ... | ./receiver */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>

static void set_velocity(double v, double w) { printf("motors v=%.3f w=%.3f\n", v, w); fflush(stdout); }

static int number(const char *line, const char *key, double *out) {
    const char *p = strstr(line, key);          /* key is e.g. "\"v\":" */
    if (!p) return 0;
    char *end; *out = strtod(p + strlen(key), &end);
    return end != p + strlen(key) && *out == *out && *out < 1e9 && *out > -1e9; /* finite */
}

int main(void) {
    char line[512];
    for (;;) {
        fd_set fds; FD_ZERO(&fds); FD_SET(0, &fds);
        struct timeval tv = {0, 300000};         /* the watchdog: 300 ms */
        if (select(1, &fds, NULL, NULL, &tv) <= 0) { set_velocity(0, 0); continue; }
        if (!fgets(line, sizeof line, stdin)) { set_velocity(0, 0); return 0; }
        double v, w;
        if (strstr(line, "\"stop\":true") || !number(line, "\"v\":", &v) || !number(line, "\"w\":", &w))
            set_velocity(0, 0);
        else
            set_velocity(v, w);
    }
}
