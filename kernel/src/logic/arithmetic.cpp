// Arithmetic of the ProbLog language: the evaluation of `is/2` and the
// comparison builtins' operands (integers with overflow checks, floats, and
// the functions ProbLog2 accepts).

#include <cmath>

#include "grounder.hpp"

namespace semap::logic {

uint32_t Grounder::numCell(const Num& n) {
  return newGT(n.isInt ? st_.integer(n.i) : st_.floating(n.f));
}

Grounder::Num Grounder::evalT(TermId t, VarMap* vm) {
  if (st_.tag(t) == TermTag::Var) {
    if (!vm || (*vm)[st_.varIndex(t)] == kNone) fail("InstantiationError", "arithmetic on an unbound variable");
    return eval((*vm)[st_.varIndex(t)]);
  }
  switch (st_.tag(t)) {
    case TermTag::Int: return Num{true, st_.intValue(t), 0};
    case TermTag::Float: return Num{false, 0, st_.floatValue(t)};
    case TermTag::Atom:
    case TermTag::Compound: {
      const uint32_t k = st_.arity(t);
      std::vector<Num> args;
      for (uint32_t i = 0; i < k; ++i) args.push_back(evalT(st_.arg(t, i), vm));
      return evalCompound(st_.name(t), k, args.data());
    }
    default: fail("TypeError", "'" + st_.str(t) + "' is not a number");
  }
}

Grounder::Num Grounder::eval(uint32_t h) {
  h = deref(h);
  const Cell c = heap_[h];
  if (c.tag == REF) fail("InstantiationError", "arithmetic on an unbound variable");
  if (c.tag == GT) return evalT(c.a, nullptr);
  std::vector<Num> args;
  for (uint32_t i = 0; i < c.arity; ++i) args.push_back(eval(c.b + i));
  return evalCompound(c.a, c.arity, args.data());
}

Grounder::Num Grounder::evalCompound(SymbolId name, uint32_t arity, const Num* a) {
  const std::string& f = st_.symbolName(name);
  auto F = [](double v) { return Num{false, 0, v}; };
  auto I = [](int64_t v) { return Num{true, v, 0}; };
  auto needInt = [&](const Num& x) {
    if (!x.isInt) fail("TypeError", "'" + f + "' needs integers");
    return x.i;
  };
  // Integers are 64-bit (ProbLog2's are unbounded): a result that does not
  // fit is an error, never a wrapped value.
  auto overflow = [&]() -> Num {
    fail("EvaluationError", "integer overflow in '" + f + "/" + std::to_string(arity) +
                                "' (integers are 64-bit: -9223372036854775808..9223372036854775807)");
  };
  // A float's integer value (after rounding by `f`): an error when it is not
  // finite or out of the 64-bit range.
  auto toInt = [&](double v) -> Num {
    if (!std::isfinite(v))
      fail("EvaluationError", "'" + f + "' of the non-finite float " + formatFloat(v) + " has no integer value");
    if (v >= 9223372036854775808.0 || v < -9223372036854775808.0) return overflow();
    return I(static_cast<int64_t>(v));
  };
  if (arity == 0) {
    if (f == "pi") return F(M_PI);
    if (f == "e") return F(M_E);
    if (f == "inf" || f == "infinite") return F(INFINITY);
    if (f == "nan") return F(NAN);
    if (f == "epsilon") return F(2.220446049250313e-16);
    if (f == "max_tagged_integer") return I((int64_t(1) << 60) - 1);
    if (f == "random") return F(0.5);
    fail("TypeError", "'" + f + "' is not an arithmetic function");
  }
  if (arity == 1) {
    const Num& x = a[0];
    if (f == "-") {
      if (!x.isInt) return F(-x.f);
      if (x.i == INT64_MIN) return overflow();
      return I(-x.i);
    }
    if (f == "+") return x;
    if (f == "abs") {
      if (!x.isInt) return F(std::fabs(x.f));
      if (x.i == INT64_MIN) return overflow();
      return I(x.i < 0 ? -x.i : x.i);
    }
    if (f == "sign") return x.isInt ? I((x.i > 0) - (x.i < 0)) : F((x.f > 0) - (x.f < 0));
    if (f == "sqrt") return F(std::sqrt(x.value()));
    if (f == "exp") return F(std::exp(x.value()));
    if (f == "log") {
      if (x.value() <= 0) fail("EvaluationError", "log of a non-positive number");
      return F(std::log(x.value()));
    }
    if (f == "log2" || f == "log10") {
      if (x.value() <= 0) fail("EvaluationError", f + " of a non-positive number");
      return F(f == "log2" ? std::log2(x.value()) : std::log10(x.value()));
    }
    if (f == "sin") return F(std::sin(x.value()));
    if (f == "cos") return F(std::cos(x.value()));
    if (f == "tan") return F(std::tan(x.value()));
    if (f == "asin") return F(std::asin(x.value()));
    if (f == "acos") return F(std::acos(x.value()));
    if (f == "atan") return F(std::atan(x.value()));
    if (f == "sinh") return F(std::sinh(x.value()));
    if (f == "cosh") return F(std::cosh(x.value()));
    if (f == "tanh") return F(std::tanh(x.value()));
    // Python's math module, which ProbLog2's arithmetic exposes
    if (f == "erf") return F(std::erf(x.value()));
    if (f == "erfc") return F(std::erfc(x.value()));
    if (f == "lgamma") {
      if (x.value() <= 0 && std::floor(x.value()) == x.value())
        fail("EvaluationError", "lgamma of a non-positive integer");
      return F(std::lgamma(x.value()));
    }
    if (f == "gamma") {
      if (x.value() <= 0 && std::floor(x.value()) == x.value())
        fail("EvaluationError", "gamma of a non-positive integer");
      return F(std::tgamma(x.value()));
    }
    if (f == "float") return F(x.value());
    // as ProbLog2 (Python): integer/1 is int(), truncating; round/1 rounds
    // halves to even (round(2.5) = 2, round(3.5) = 4)
    if (f == "integer") return x.isInt ? x : toInt(std::trunc(x.f));
    if (f == "round") {
      if (x.isInt) return x;
      double r = std::floor(x.f);
      const double d = x.f - r;
      if (d > 0.5 || (d == 0.5 && std::fmod(r, 2.0) != 0)) r += 1;
      return toInt(r);
    }
    if (f == "truncate") return x.isInt ? x : toInt(std::trunc(x.f));
    if (f == "floor") return x.isInt ? x : toInt(std::floor(x.f));
    if (f == "ceiling" || f == "ceil") return x.isInt ? x : toInt(std::ceil(x.f));
    if (f == "float_integer_part") return F(std::trunc(x.value()));
    if (f == "float_fractional_part") return F(x.value() - std::trunc(x.value()));
    if (f == "\\") return I(~needInt(x));
    if (f == "msb") {
      if (needInt(x) <= 0) fail("EvaluationError", "msb of a non-positive integer");
      return I(63 - __builtin_clzll(static_cast<unsigned long long>(x.i)));
    }
    fail("TypeError", "'" + f + "/1' is not an arithmetic function");
  }
  if (arity == 2) {
    const Num &x = a[0], &y = a[1];
    const bool ints = x.isInt && y.isInt;
    int64_t r = 0;
    if (f == "+") {
      if (!ints) return F(x.value() + y.value());
      return __builtin_add_overflow(x.i, y.i, &r) ? overflow() : I(r);
    }
    if (f == "-") {
      if (!ints) return F(x.value() - y.value());
      return __builtin_sub_overflow(x.i, y.i, &r) ? overflow() : I(r);
    }
    if (f == "*") {
      if (!ints) return F(x.value() * y.value());
      return __builtin_mul_overflow(x.i, y.i, &r) ? overflow() : I(r);
    }
    if (f == "/") {
      if (y.value() == 0) fail("EvaluationError", "division by zero");
      return F(x.value() / y.value());
    }
    if (f == "//" || f == "div") {  // floor division, as Python's // (ProbLog2)
      int64_t m = needInt(y);
      if (m == 0) fail("EvaluationError", "division by zero");
      if (needInt(x) == INT64_MIN && m == -1) return overflow();
      int64_t q = x.i / m;
      if ((x.i % m != 0) && ((x.i < 0) != (m < 0))) --q;
      return I(q);
    }
    if (f == "mod" || f == "rem") {  // Python's %, the sign of the divisor (ProbLog2: rem is mod too)
      int64_t m = needInt(y);
      if (m == 0) fail("EvaluationError", "modulo by zero");
      if (m == -1) {
        needInt(x);
        return I(0);  // also for INT64_MIN, where % traps
      }
      int64_t q = needInt(x) % m;
      if (q != 0 && ((q < 0) != (m < 0))) q += m;
      return I(q);
    }
    if (f == "min") return (x.value() <= y.value()) ? x : y;
    if (f == "max") return (x.value() >= y.value()) ? x : y;
    if (f == "**" || f == "^") {
      if (ints && y.i >= 0) {
        // by squaring: a squared base that overflows means the result does
        int64_t result = 1, base = x.i;
        for (int64_t e = y.i; e > 0;) {
          if ((e & 1) && __builtin_mul_overflow(result, base, &result)) return overflow();
          e >>= 1;
          if (e > 0 && __builtin_mul_overflow(base, base, &base)) return overflow();
        }
        return I(result);
      }
      if (x.value() == 0 && y.value() < 0) fail("EvaluationError", "division by zero (0 to a negative power)");
      return F(std::pow(x.value(), y.value()));
    }
    if (f == "atan2" || f == "atan") return F(std::atan2(x.value(), y.value()));
    if (f == ">>" || f == "<<") {
      const int64_t v = needInt(x), s = needInt(y);
      if (s < 0) fail("EvaluationError", "negative shift count in '" + f + "'");
      if (f == ">>") return I(s >= 64 ? (v < 0 ? -1 : 0) : (v >> s));
      if (v == 0) return I(0);
      if (s >= 64 || v > (INT64_MAX >> s) || v < (INT64_MIN >> s)) return overflow();
      return I(static_cast<int64_t>(static_cast<uint64_t>(v) << s));
    }
    if (f == "/\\") return I(needInt(x) & needInt(y));
    if (f == "\\/") return I(needInt(x) | needInt(y));
    if (f == "xor") return I(needInt(x) ^ needInt(y));
    if (f == "log") return F(std::log(y.value()) / std::log(x.value()));
    if (f == "copysign") return F(std::copysign(x.value(), y.value()));
    if (f == "gcd") {
      auto mag = [](int64_t v) {
        return v < 0 ? uint64_t(0) - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
      };
      uint64_t p = mag(needInt(x)), q = mag(needInt(y));
      while (q) {
        uint64_t t = p % q;
        p = q;
        q = t;
      }
      if (p > static_cast<uint64_t>(INT64_MAX)) return overflow();
      return I(static_cast<int64_t>(p));
    }
    fail("TypeError", "'" + f + "/2' is not an arithmetic function");
  }
  fail("TypeError", "'" + f + "/" + std::to_string(arity) + "' is not an arithmetic function");
}


}  // namespace semap::logic
