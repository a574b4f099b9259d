/* The functions of block.h (FMI-independent; see there). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "block.h"

/* FNV-1a of the first ``length`` characters of ``name``: the home slot of a name in
 * the block's tables. */
static unsigned name_hash(const char *name, size_t length) {
    unsigned hash = 2166136261u;
    for (size_t i = 0; i < length; i++) hash = (hash ^ (unsigned char)name[i]) * 16777619u;
    return hash & (BLOCK_SLOTS - 1);
}

/* A free slot of ``table`` from the home of the first ``length`` characters of name. */
static unsigned free_slot(const unsigned short table[BLOCK_SLOTS], const char *name,
                          size_t length) {
    unsigned slot = name_hash(name, length);
    while (table[slot] != 0) slot = (slot + 1) & (BLOCK_SLOTS - 1);
    return slot;
}

/* "name[index]" (index 1 .. 999) into element, of at most size bytes; 0 if too long. */
static int element_name(const char *name, int index, char *element, size_t size) {
    size_t length = strlen(name);
    if (length + 6 > size) return 0;
    memcpy(element, name, length);
    element[length++] = '[';
    if (index >= 100) element[length++] = (char)('0' + index / 100);
    if (index >= 10) element[length++] = (char)('0' + index / 10 % 10);
    element[length++] = (char)('0' + index % 10);
    element[length++] = ']';
    element[length] = '\0';
    return 1;
}

/* The tables of names: every variable at the first free slot from the home of its name
 * (the names of a model description are unique), and every vector "v" at the home of
 * its name, with the position of v[1] and how many of v[1], v[2], ... follow it in the
 * table. */
static void index_names(Block *block) {
    block->indexed = 1;
    if (block->count > BLOCK_SLOTS / 4 * 3) return;
    for (size_t i = 0; i < block->count; i++) {
        const char *name = block->variables[i].name;
        size_t length = strlen(name);
        block->slots[free_slot(block->slots, name, length)] = (unsigned short)(i + 1);
        if (length <= 3 || strcmp(name + length - 3, "[1]") != 0) continue;
        char base[64], element[64];
        size_t elements = 1;
        if (length - 3 >= sizeof base) continue;
        memcpy(base, name, length - 3);
        base[length - 3] = '\0';
        while (i + elements < block->count && elements < 255 &&
                element_name(base, (int)elements + 1, element, sizeof element) &&
                strcmp(block->variables[i + elements].name, element) == 0)
            elements++;
        unsigned slot = free_slot(block->vectors, base, length - 3);
        block->vectors[slot] = (unsigned short)(i + 1);
        block->vector_sizes[slot] = (unsigned char)elements;
    }
}

int block_index(Block *block, const char *name) {
    if (!block->indexed) index_names(block);
    if (block->count > BLOCK_SLOTS / 4 * 3) {
        for (size_t i = 0; i < block->count; i++)
            if (strcmp(block->variables[i].name, name) == 0) return (int)i;
        return -1;
    }
    for (unsigned slot = name_hash(name, strlen(name)); block->slots[slot] != 0;
            slot = (slot + 1) & (BLOCK_SLOTS - 1))
        if (strcmp(block->variables[block->slots[slot] - 1].name, name) == 0)
            return block->slots[slot] - 1;
    return -1;
}

double block_value(Block *block, const char *name) {
    return block->values[block_index(block, name)];
}

void block_set(Block *block, const char *name, double value) {
    block->values[block_index(block, name)] = value;
}

/* The position of name[1] if name[1] .. name[size] follow each other in the table, else
 * -1 (their positions are then looked up one by one). */
static int vector_index(Block *block, const char *name, int size) {
    if (!block->indexed) index_names(block);
    size_t length = strlen(name);
    if (block->count > BLOCK_SLOTS / 4 * 3) return -1;
    for (unsigned slot = name_hash(name, length); block->vectors[slot] != 0;
            slot = (slot + 1) & (BLOCK_SLOTS - 1)) {
        const char *first = block->variables[block->vectors[slot] - 1].name;
        if (strncmp(first, name, length) == 0 && first[length] == '[')
            return block->vector_sizes[slot] >= size ? block->vectors[slot] - 1 : -1;
    }
    return -1;
}

/* The position of the element ``name[index]``. */
static int element_index(Block *block, const char *name, int index) {
    char element[64];
    return element_name(name, index, element, sizeof element) ? block_index(block, element)
                                                               : -1;
}

void block_vector(Block *block, const char *name, int size, double *out) {
    int first = vector_index(block, name, size);
    for (int i = 0; i < size; i++)
        out[i] = block->values[first >= 0 ? first + i : element_index(block, name, i + 1)];
}

void block_set_vector(Block *block, const char *name, int size, const double *values) {
    int first = vector_index(block, name, size);
    for (int i = 0; i < size; i++)
        block->values[first >= 0 ? first + i : element_index(block, name, i + 1)] = values[i];
}

int block_choice(Block *block, const char *name) {
    return (int)block->values[block_index(block, name)];
}

const char *block_text(Block *block, const char *name) {
    return block->texts + (size_t)block_index(block, name) * BLOCK_TEXT_SIZE;
}

int block_check_sample_time(Block *block, double h, const char *name, const char *what) {
    double dT = block_value(block, name);
    if (fabs(h - dT) > 1e-9 * dT)
        return block_invalid(block, "communication step h = %g s differs from the %s %s = %g "
                             "s; set %s to the communication step", h, what, name, dT, name);
    return 0;
}

int block_invalid(Block *block, const char *format, ...) {
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(block->error, block->error_size, format, arguments);
    va_end(arguments);
    return -1;
}

int block_model_error(Block *block, const char *message) {
    char context[1024];
    block_context(block, context, sizeof context);
    return block_invalid(block, "%s (%s)", message, context);
}

int block_value_error(Block *block, const char *format, ...) {
    char message[920] = "ValueError: ";
    const size_t prefix = strlen(message);
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(message + prefix, sizeof message - prefix, format, arguments);
    va_end(arguments);
    return block_model_error(block, message);
}

void block_repr(double value, char *out, size_t size) {
    if (isnan(value)) { snprintf(out, size, "nan"); return; }
    if (isinf(value)) { snprintf(out, size, value > 0 ? "inf" : "-inf"); return; }
    if (value == floor(value) && fabs(value) < 1e16) {  /* Python: "1.0", "1e+16" */
        snprintf(out, size, "%.1f", value);
        return;
    }
    for (int digits = 1; digits <= 17; digits++) {  /* the shortest that reads back */
        snprintf(out, size, "%.*g", digits, value);
        if (strtod(out, NULL) == value) return;
    }
}

int block_finite_at(Block *block, const int positions[], size_t count, double values[]) {
    for (size_t i = 0; i < count; i++) {
        values[i] = block->values[positions[i]];
        if (!isfinite(values[i])) {
            char text[8];
            block_repr(values[i], text, sizeof text);
            return block_invalid(block, "input %s = %s is not finite",
                                 block->variables[positions[i]].name, text);
        }
    }
    return 0;
}

int block_finite_inputs(Block *block, const char *const names[], size_t count,
                        double values[]) {
    for (size_t i = 0; i < count; i++) {
        int position = block_index(block, names[i]);
        if (block_finite_at(block, &position, 1, &values[i]) != 0) return -1;
    }
    return 0;
}

/* Dragon4's unique digits of x (numpy's format_float_positional or _scientific) cut off
 * at 8 digits after the point: how many there are, its zeros trimmed. */
static int digits_of(double x, int scientific, char *out, size_t size) {
    for (int k = 0; k < 8; k++) {
        snprintf(out, size, scientific ? "%.*e" : "%.*f", k, x);
        if (strtod(out, NULL) == x) return k;
    }
    snprintf(out, size, scientific ? "%.8e" : "%.8f", x);
    char *end = scientific ? strchr(out, 'e') : out + strlen(out);
    int k = 8;
    for (; k > 0 && end[-1] == '0'; k--, end--) memmove(end - 1, end, strlen(end) + 1);
    return k;
}

void block_array_str(int n, const double *values, char *out, size_t size) {
    double low = INFINITY, high = 0.0;
    int negative_inf = 0;
    for (int i = 0; i < n; i++) {
        double magnitude = fabs(values[i]);
        if (isfinite(values[i]) && magnitude != 0.0) {
            low = fmin(low, magnitude);
            high = fmax(high, magnitude);
        }
        negative_inf |= isinf(values[i]) && values[i] < 0.0;
    }
    /* numpy's FloatingFormat: exponential if a non-zero magnitude is >= 1e8 or < 1e-4, or
     * the largest over the smallest > 1000; the pads line the values up on the point */
    int scientific = high > 0.0 && (high >= 1e8 || low < 1e-4 || high / low > 1000.0);
    char text[n][48];
    int point[n], fraction[n];
    int pad_left = 0, pad_right = 0, exponent = 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(values[i])) continue;
        fraction[i] = digits_of(values[i], scientific, text[i], sizeof text[i]);
        point[i] = (int)strcspn(text[i], ".e");
        pad_left = point[i] > pad_left ? point[i] : pad_left;
        pad_right = fraction[i] > pad_right ? fraction[i] : pad_right;
        if (scientific) {
            int length = (int)strlen(strchr(text[i], 'e') + 2);  /* "e-05": 2 */
            exponent = length > exponent ? length : exponent;
        }
    }
    int precision = pad_right;  /* scientific: the digits of every mantissa */
    if (scientific) pad_right = exponent + 2 + precision;
    for (int i = 0; i < n; i++)  /* room for "nan", "inf" or "-inf" */
        if (!isfinite(values[i])) {
            int room = 3 + negative_inf - (pad_right + 1);
            pad_left = room > pad_left ? room : pad_left;
        }
    size_t used = (size_t)snprintf(out, size, "[");
    for (int i = 0; i < n && used < size; i++) {
        double x = values[i];
        if (i > 0) used += (size_t)snprintf(out + used, size - used, " ");
        if (used >= size) break;
        if (!isfinite(x)) {
            used += (size_t)snprintf(out + used, size - used, "%*s", pad_left + pad_right + 1,
                                     isnan(x) ? "nan" : x > 0.0 ? "inf" : "-inf");
        } else if (scientific) {  /* the digits of x to the precision (Dragon4's min_digits) */
            char mantissa[48];
            snprintf(mantissa, sizeof mantissa, "%.*e", precision, x);
            const char *e = strchr(mantissa, 'e');
            int whole = (int)strcspn(mantissa, ".e");
            used += (size_t)snprintf(out + used, size - used, "%*.*s.%.*se%c%0*d", pad_left,
                                     whole, mantissa, precision,
                                     precision ? mantissa + whole + 1 : "", e[1], exponent,
                                     abs(atoi(e + 2)));
        } else {
            used += (size_t)snprintf(out + used, size - used, "%*.*s.%-*.*s", pad_left,
                                     point[i], text[i], pad_right, fraction[i],
                                     fraction[i] ? text[i] + point[i] + 1 : "");
        }
    }
    if (used < size) snprintf(out + used, size - used, "]");
}

int block_finite_vector(Block *block, const char *name, int size, double *out) {
    block_vector(block, name, size, out);
    for (int i = 0; i < size; i++)
        if (!isfinite(out[i])) {
            char text[48 * 8];
            block_array_str(size, out, text, sizeof text);
            return block_invalid(block, "input %s = %s is not finite", name, text);
        }
    return 0;
}

void block_text_repr(const char *text, char *out, size_t size) {
    char quote = strchr(text, '\'') != NULL && strchr(text, '"') == NULL ? '"' : '\'';
    size_t j = 0;
    if (size < 3) return;
    out[j++] = quote;
    for (const char *c = text; *c != '\0' && j + 3 < size; c++) {
        if (*c == quote || *c == '\\') out[j++] = '\\';
        out[j++] = *c;
    }
    out[j++] = quote;
    out[j] = '\0';
}

static int unusual(double value) {
    return value != 0.0 && (!isfinite(value) || fabs(value) < 1e-100 || fabs(value) > 1e100);
}

/* A string parameter differs from its start when its text is not the start choice. */
static int changed(const Block *block, size_t i) {
    const Variable *v = &block->variables[i];
    if (v->kind == STRING)
        return strcmp(block->texts + i * BLOCK_TEXT_SIZE, v->choices[(int)v->start]) != 0;
    return block->values[i] != v->start;
}

/* One "name = value" of the context, as Python writes the value there: a real with
 * "%.6g", an integer and a text as repr(). */
static int context_item(const Block *block, size_t i, char *out, size_t size) {
    const Variable *v = &block->variables[i];
    if (v->kind == STRING) {
        char quoted[2 * BLOCK_TEXT_SIZE + 2];
        block_text_repr(block->texts + i * BLOCK_TEXT_SIZE, quoted, sizeof quoted);
        return snprintf(out, size, "%s = %s", v->name, quoted);
    }
    if (v->kind == INTEGER) return snprintf(out, size, "%s = %.0f", v->name, block->values[i]);
    return snprintf(out, size, "%s = %.6g", v->name, block->values[i]);
}

void block_context(const Block *block, char *out, size_t size) {
    int shown[64], count = 0, far = 0;
    for (size_t i = 0; i < block->count && count < 64; i++)
        if (block->variables[i].causality != OUTPUT && block->variables[i].kind == REAL &&
                unusual(block->values[i]))
            shown[count++] = (int)i, far = 1;
    if (!far) {
        for (size_t i = 0; i < block->count && count < 64; i++)
            if (block->variables[i].causality == INPUT) shown[count++] = (int)i;
        for (size_t i = 0; i < block->count && count < 64; i++)
            if (block->variables[i].causality == PARAMETER && changed(block, i))
                shown[count++] = (int)i;
    }
    if (count == 0) { snprintf(out, size, "with the default parameters"); return; }
    size_t used = (size_t)snprintf(out, size, "%s: ", far ?
        "values far outside the usual range" : "inputs and parameters set");
    for (int k = 0; k < count && k < 8 && used < size; k++) {
        if (k > 0) used += (size_t)snprintf(out + used, size - used, ", ");
        if (used < size) used += (size_t)context_item(block, (size_t)shown[k], out + used,
                                                      size - used);
    }
    if (count > 8 && used < size) snprintf(out + used, size - used, ", ...");
}
