#include "scenario.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void trim(char *s) {
  size_t n = strlen(s);
  while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
  size_t i = 0;
  while (s[i] && isspace((unsigned char)s[i])) i++;
  if (i) memmove(s, s + i, n - i + 1);
  n = strlen(s);
  if (n >= 2 && ((s[0] == '\'' && s[n - 1] == '\'') || (s[0] == '"' && s[n - 1] == '"'))) {
    memmove(s, s + 1, n - 2);
    s[n - 2] = '\0';
  }
}

static void put(cgnc_kv *kv, const char *key, const char *value) {
  for (int i = 0; i < kv->n; i++) {
    if (strcmp(kv->key[i], key) == 0) {
      snprintf(kv->value[i], sizeof kv->value[i], "%.95s", value);
      return;
    }
  }
  if (kv->n >= CGNC_MAX_KEYS) return;
  snprintf(kv->key[kv->n], sizeof kv->key[kv->n], "%.95s", key);
  snprintf(kv->value[kv->n], sizeof kv->value[kv->n], "%.95s", value);
  kv->n++;
}

bool cgnc_kv_read(cgnc_kv *kv, const char *path, char *err, size_t errlen) {
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "cannot open %s", path);
    return false;
  }
  char line[512], section[96] = "";
  while (fgets(line, sizeof line, f)) {
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    size_t indent = strspn(line, " ");
    char *colon = strchr(line, ':');
    if (!colon || line[indent] == '-') continue;         /* list items (vectors) are not needed */
    *colon = '\0';
    char key[96], value[400];
    snprintf(key, sizeof key, "%s", line + indent);
    snprintf(value, sizeof value, "%s", colon + 1);
    trim(key);
    trim(value);
    if (indent == 0) {
      snprintf(section, sizeof section, "%s", key);
      if (value[0]) put(kv, key, value);                 /* top-level scalar (name, description) */
    } else if (section[0] && value[0]) {
      char full[200];
      snprintf(full, sizeof full, "%s.%s", section, key);
      put(kv, full, value);
    }
  }
  fclose(f);
  return true;
}

bool cgnc_kv_set(cgnc_kv *kv, const char *assignment) {
  const char *eq = strchr(assignment, '=');
  if (!eq || eq == assignment || !strchr(assignment, '.')) return false;
  char key[96], value[96];
  snprintf(key, sizeof key, "%.*s", (int)(eq - assignment), assignment);
  snprintf(value, sizeof value, "%s", eq + 1);
  trim(key);
  trim(value);
  put(kv, key, value);
  return true;
}

const char *cgnc_kv_get(const cgnc_kv *kv, const char *key) {
  for (int i = 0; i < kv->n; i++)
    if (strcmp(kv->key[i], key) == 0) return kv->value[i];
  return NULL;
}

double cgnc_kv_number(const cgnc_kv *kv, const char *key, double fallback, bool *ok) {
  const char *v = cgnc_kv_get(kv, key);
  if (!v) return fallback;
  char *end = NULL;
  double x = strtod(v, &end);
  if (end == v || *end != '\0') {
    if (ok) *ok = false;
    return fallback;
  }
  return x;
}
