/* vsnprintf and snprintf for the firmware, replacing newlib's. newlib-nano's string formatter
 * references _realloc_r (it can grow a heap-backed string) and so pulls malloc and _sbrk into
 * the image, although the libraries only ever format a Status message into a fixed buffer.
 * Linked before libc, these definitions win and newlib's are never pulled in.
 *
 * Supports what the libraries use: flags '-' '0' '+' ' ', width and precision (digits or '*'),
 * length hh h l ll z j t, conversions d i u x X o c s p % and f e g (doubles, printed to at most
 * 9 significant digits: enough for an error message, with no tables and no heap). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* The host test (tests/firmware/tiny_printf_test.cc) builds this file under other names, to
 * compare it with the C library's printf without replacing it. */
#if defined(RLS_TINY_PRINTF_HOST_TEST)
#define vsnprintf rls_tiny_vsnprintf
#define snprintf rls_tiny_snprintf
int rls_tiny_vsnprintf(char* out, size_t capacity, const char* format, va_list args);
int rls_tiny_snprintf(char* out, size_t capacity, const char* format, ...);
#endif

typedef struct {
  char* out;
  size_t capacity; /* bytes of out, including the final NUL */
  size_t length;   /* characters produced, even past capacity (the return value) */
} Sink;

static void put(Sink* s, char c) {
  if (s->length + 1 < s->capacity) s->out[s->length] = c;
  ++s->length;
}

static void pad(Sink* s, char c, int count) {
  for (int i = 0; i < count; ++i)
    put(s, c);
}

typedef struct {
  int left;  /* '-' */
  int zero;  /* '0' */
  int plus;  /* '+' */
  int space; /* ' ' */
  int width;
  int precision; /* -1: none */
} Spec;

/* Emits a prefix (sign, 0x) and digits[0..count) with the field's padding. */
static void emit_number(Sink* s, const Spec* spec, const char* prefix, const char* digits,
                        int count) {
  int prefix_length = 0;
  while (prefix[prefix_length] != '\0')
    ++prefix_length;
  int zeros = spec->precision > count ? spec->precision - count : 0;
  int total = prefix_length + zeros + count;
  const int fill = spec->width > total ? spec->width - total : 0;
  if (!spec->left && !(spec->zero && spec->precision < 0)) pad(s, ' ', fill);
  for (int i = 0; i < prefix_length; ++i)
    put(s, prefix[i]);
  if (!spec->left && spec->zero && spec->precision < 0) pad(s, '0', fill);
  pad(s, '0', zeros);
  for (int i = 0; i < count; ++i)
    put(s, digits[i]);
  if (spec->left) pad(s, ' ', fill);
}

static int to_digits(uint64_t value, unsigned base, int upper, char* out) {
  const char* set = upper ? "0123456789ABCDEF" : "0123456789abcdef";
  char reversed[24];
  int count = 0;
  do {
    reversed[count++] = set[value % base];
    value /= base;
  } while (value != 0);
  for (int i = 0; i < count; ++i)
    out[i] = reversed[count - 1 - i];
  return count;
}

static const char* sign_of(int negative, const Spec* spec) {
  if (negative) return "-";
  if (spec->plus) return "+";
  return spec->space ? " " : "";
}

/* %f %e %g, simplified: fixed notation with `precision` decimals (6 by default; %g trims zeros)
 * while the value is below 1e9, else d.ddde+XX. Not correctly rounded in the last digit. */
static void emit_double(Sink* s, const Spec* spec, double value, char conversion) {
  char digits[48];
  int count = 0;
  const int negative = value < 0;
  if (negative) value = -value;
  if (value != value) {
    emit_number(s, spec, "", "nan", 3);
    return;
  }
  if (value > 1.7976931348623157e308) {
    emit_number(s, spec, sign_of(negative, spec), "inf", 3);
    return;
  }
  int precision = spec->precision < 0 ? 6 : spec->precision;
  if (precision > 9) precision = 9;
  int exponent = 0;
  const int scientific =
      conversion == 'e' || value >= 1e9 || (conversion == 'g' && value != 0 && value < 1e-4);
  if (scientific) {
    while (value >= 10) {
      value /= 10;
      ++exponent;
    }
    while (value != 0 && value < 1) {
      value *= 10;
      --exponent;
    }
  }
  uint64_t scale = 1;
  for (int i = 0; i < precision; ++i)
    scale *= 10;
  uint64_t scaled = (uint64_t)(value * (double)scale + 0.5);
  uint64_t whole = scaled / scale;
  uint64_t fraction = scaled % scale;
  if (scientific && whole >= 10) { /* rounding carried into a new digit */
    whole = 1;
    ++exponent;
  }
  count = to_digits(whole, 10, 0, digits);
  if (precision > 0) {
    char fraction_digits[12];
    for (int i = precision - 1; i >= 0; --i) {
      fraction_digits[i] = (char)('0' + fraction % 10);
      fraction /= 10;
    }
    int keep = precision;
    if (conversion == 'g') { /* %g drops trailing zeros, and the point with them */
      while (keep > 0 && fraction_digits[keep - 1] == '0')
        --keep;
    }
    if (keep > 0) {
      digits[count++] = '.';
      for (int i = 0; i < keep; ++i)
        digits[count++] = fraction_digits[i];
    }
  }
  if (scientific) {
    digits[count++] = 'e';
    digits[count++] = exponent < 0 ? '-' : '+';
    const int magnitude = exponent < 0 ? -exponent : exponent;
    if (magnitude < 10) digits[count++] = '0';
    count += to_digits((uint64_t)magnitude, 10, 0, digits + count);
  }
  Spec plain = *spec;
  plain.precision = -1;
  emit_number(s, &plain, sign_of(negative, spec), digits, count);
}

int vsnprintf(char* out, size_t capacity, const char* format, va_list args) {
  Sink s = {out, capacity, 0};
  for (const char* f = format; *f != '\0'; ++f) {
    if (*f != '%') {
      put(&s, *f);
      continue;
    }
    Spec spec = {0, 0, 0, 0, 0, -1};
    for (;; ++f) {
      const char c = f[1];
      if (c == '-') {
        spec.left = 1;
      } else if (c == '0') {
        spec.zero = 1;
      } else if (c == '+') {
        spec.plus = 1;
      } else if (c == ' ') {
        spec.space = 1;
      } else if (c != '#') {
        break;
      }
    }
    ++f;
    if (*f == '*') {
      spec.width = va_arg(args, int);
      if (spec.width < 0) {
        spec.left = 1;
        spec.width = -spec.width;
      }
      ++f;
    } else {
      while (*f >= '0' && *f <= '9')
        spec.width = spec.width * 10 + (*f++ - '0');
    }
    if (*f == '.') {
      ++f;
      spec.precision = 0;
      if (*f == '*') {
        spec.precision = va_arg(args, int);
        ++f;
      } else {
        while (*f >= '0' && *f <= '9')
          spec.precision = spec.precision * 10 + (*f++ - '0');
      }
    }
    int longs = 0; /* 0 int, 1 long, 2 long long, 3 size_t/ptrdiff_t, 4 intmax_t */
    for (;; ++f) {
      if (*f == 'l') {
        ++longs;
      } else if (*f == 'z' || *f == 't') {
        longs = 3;
      } else if (*f == 'j') {
        longs = 4;
      } else if (*f != 'h') {
        break;
      }
    }
    char digits[24];
    switch (*f) {
      case 'd':
      case 'i': {
        int64_t v;
        if (longs == 0) {
          v = va_arg(args, int);
        } else if (longs == 1) {
          v = va_arg(args, long);
        } else if (longs == 3) {
          v = va_arg(args, ptrdiff_t);
        } else if (longs == 4) {
          v = va_arg(args, intmax_t);
        } else {
          v = va_arg(args, long long);
        }
        const uint64_t magnitude = v < 0 ? ~(uint64_t)v + 1 : (uint64_t)v;
        emit_number(&s, &spec, sign_of(v < 0, &spec), digits, to_digits(magnitude, 10, 0, digits));
        break;
      }
      case 'u':
      case 'x':
      case 'X':
      case 'o': {
        uint64_t v;
        if (longs == 0) {
          v = va_arg(args, unsigned);
        } else if (longs == 1) {
          v = va_arg(args, unsigned long);
        } else if (longs == 3) {
          v = va_arg(args, size_t);
        } else if (longs == 4) {
          v = va_arg(args, uintmax_t);
        } else {
          v = va_arg(args, unsigned long long);
        }
        const unsigned base = *f == 'u' ? 10u : *f == 'o' ? 8u : 16u;
        emit_number(&s, &spec, "", digits, to_digits(v, base, *f == 'X', digits));
        break;
      }
      case 'p': {
        const uintptr_t v = (uintptr_t)va_arg(args, void*);
        emit_number(&s, &spec, "0x", digits, to_digits(v, 16, 0, digits));
        break;
      }
      case 'c': {
        digits[0] = (char)va_arg(args, int);
        emit_number(&s, &spec, "", digits, 1);
        break;
      }
      case 's': {
        const char* text = va_arg(args, const char*);
        if (text == NULL) text = "(null)";
        int length = 0;
        while (text[length] != '\0' && (spec.precision < 0 || length < spec.precision))
          ++length;
        Spec plain = spec;
        plain.precision = -1;
        plain.zero = 0;
        emit_number(&s, &plain, "", text, length);
        break;
      }
      case 'f':
      case 'F':
      case 'e':
      case 'E':
      case 'g':
      case 'G':
        emit_double(&s, &spec, va_arg(args, double),
                    (char)(*f == 'F'   ? 'f'
                           : *f == 'E' ? 'e'
                           : *f == 'G' ? 'g'
                                       : *f));
        break;
      case '%':
        put(&s, '%');
        break;
      case '\0': /* a lone '%' at the end */
        --f;
        break;
      default: /* unknown conversion: print it as it was written */
        put(&s, '%');
        put(&s, *f);
        break;
    }
  }
  if (capacity != 0) s.out[s.length < capacity ? s.length : capacity - 1] = '\0';
  return (int)s.length;
}

int snprintf(char* out, size_t capacity, const char* format, ...) {
  va_list args;
  va_start(args, format);
  const int length = vsnprintf(out, capacity, format, args);
  va_end(args);
  return length;
}
