#include <stdarg.h>
#include <stdio.h>

extern void fmi2_test_log_sink(void *env, const char *instance, int status,
                               const char *category, const char *message);

void fmi2_test_logger(void *env, const char *instance, int status,
                      const char *category, const char *format, ...) {
  char message[8192];
  va_list args;
  va_start(args, format);
  vsnprintf(message, sizeof message, format, args);
  va_end(args);
  fmi2_test_log_sink(env, instance, status, category, message);
}
