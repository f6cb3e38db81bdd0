#include "accrete/core/urscript.h"

#include "accrete/core/errors.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <istream>
#include <optional>
#include <string_view>

namespace accrete::core {

namespace {

// A cursor over one statement.
class Statement {
public:
  Statement(std::string_view text, int line, const std::string& file)
      : s_(text), line_(line), file_(file) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw Error("line " + std::to_string(line_) + ": " + message, file_);
  }

  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
  }
  bool done() {
    skipSpace();
    return i_ >= s_.size();
  }
  bool take(char c) {
    skipSpace();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!take(c))
      fail(std::string("expected '") + c + "'");
  }
  std::string_view name() {
    skipSpace();
    const size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      ++i_;
    return s_.substr(start, i_ - start);
  }
  // Looks ahead for `name =` without consuming it unless it is there.
  std::optional<std::string_view> keyword() {
    const size_t at = i_;
    const std::string_view n = name();
    if (!n.empty() && take('=') && !(i_ < s_.size() && s_[i_] == '='))
      return n;
    i_ = at;
    return std::nullopt;
  }
  double number() {
    skipSpace();
    size_t at = i_;
    if (at < s_.size() && s_[at] == '+')
      ++at;
    double value = 0.0;
    const auto [end, ec] = std::from_chars(s_.data() + at, s_.data() + s_.size(), value);
    if (ec != std::errc() || !std::isfinite(value))
      fail("expected a number");
    i_ = size_t(end - s_.data());
    return value;
  }
  bool boolean() {
    const std::string_view n = name();
    if (n == "True")
      return true;
    if (n == "False")
      return false;
    fail("expected True or False");
  }
  std::array<double, 6> six() {
    expect('[');
    std::array<double, 6> v{};
    for (size_t k = 0; k < 6; ++k) {
      if (k > 0)
        expect(',');
      v[k] = number();
    }
    expect(']');
    return v;
  }
  // Skips one argument of a call whose arguments are not read (to the next ',' or ')' at depth 0).
  void skipArgument() {
    int depth = 0;
    bool quoted = false;
    for (; i_ < s_.size(); ++i_) {
      const char c = s_[i_];
      if (c == '"')
        quoted = !quoted;
      if (quoted)
        continue;
      if (c == '(' || c == '[')
        ++depth;
      else if ((c == ')' || c == ']') && depth > 0)
        --depth;
      else if ((c == ',' || c == ')') && depth == 0)
        return;
    }
    fail("unclosed call");
  }

private:
  std::string_view s_;
  size_t i_ = 0;
  int line_;
  const std::string& file_;
};

// A pose p[x, y, z, rx, ry, rz] (metres, axis-angle) in millimetres.
Eigen::Isometry3d poseOf(const std::array<double, 6>& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r(p[3], p[4], p[5]);
  const double angle = r.norm();
  if (angle > 0.0)
    t.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
  t.translation() = 1000.0 * Eigen::Vector3d(p[0], p[1], p[2]);
  return t;
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())))
    s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    s.remove_suffix(1);
  return s;
}

} // namespace

UrScriptProgram readUrScript(std::istream& in, const std::string& file) {
  UrScriptProgram program;
  uint32_t digital = 0;
  std::array<double, 2> analog{};
  std::string function; // the def being read
  bool inFunction = false, called = false, functionDone = false;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    std::string_view s = text;
    bool travel = false, along = false;
    if (const size_t hash = s.find('#'); hash != std::string_view::npos) {
      travel = trimmed(s.substr(hash + 1)).rfind("travel", 0) == 0;
      along = trimmed(s.substr(hash + 1)).rfind("along", 0) == 0;
      s = s.substr(0, hash);
    }
    s = trimmed(s);
    if (s.empty())
      continue;
    Statement st(s, line, file);
    const std::string_view word = st.name();
    if (word == "def") {
      if (inFunction || functionDone)
        st.fail("only one def block is read");
      function = std::string(st.name());
      st.expect('(');
      st.expect(')');
      st.expect(':');
      if (function.empty() || !st.done())
        st.fail("expected def name():");
      inFunction = true;
      continue;
    }
    if (word == "end" && st.done()) {
      if (!inFunction)
        st.fail("'end' without 'def'");
      inFunction = false;
      functionDone = true;
      continue;
    }
    if (!inFunction && functionDone && word == function) {
      st.expect('(');
      st.expect(')');
      if (!st.done() || called)
        st.fail("expected one call " + function + "()");
      called = true;
      continue;
    }
    if (functionDone)
      st.fail("statement outside the program's def block");
    if (!st.take('('))
      st.fail("unsupported statement '" + std::string(s) + "'");
    if (word == "movej" || word == "movel") {
      UrScriptMove m;
      m.kind = word == "movej" ? UrScriptMove::Kind::Joint : UrScriptMove::Kind::Linear;
      m.line = line;
      m.travel = travel;
      m.along = along;
      if (st.take('p')) {
        if (m.kind == UrScriptMove::Kind::Joint)
          st.fail("movej to a pose is not read; give joint angles");
        m.jointTarget = false;
        m.pose = poseOf(st.six());
      } else {
        const std::array<double, 6> q = st.six();
        m.q = JointVector(q.data());
      }
      double* positional[] = {&m.a, &m.v, &m.t, &m.r};
      size_t next = 0;
      while (st.take(',')) {
        if (const auto key = st.keyword()) {
          double* slot = *key == "a"   ? &m.a
                         : *key == "v" ? &m.v
                         : *key == "t" ? &m.t
                         : *key == "r" ? &m.r
                                       : nullptr;
          if (!slot)
            st.fail("unknown argument '" + std::string(*key) + "'");
          *slot = st.number();
        } else {
          if (next >= 4)
            st.fail("too many arguments");
          *positional[next++] = st.number();
        }
      }
      st.expect(')');
      if (!st.done())
        st.fail("unexpected text after the move");
      if ((m.a == 0.0 && m.t <= 0.0) || (m.v == 0.0 && m.t <= 0.0))
        st.fail("a move needs a positive speed and acceleration, or a time");
      m.digitalOut = digital;
      m.analogOut = analog;
      program.moves.push_back(m);
    } else if (word == "set_standard_digital_out") {
      const double n = st.number();
      st.expect(',');
      const bool on = st.boolean();
      st.expect(')');
      if (n != std::floor(n) || n < 0 || n > 7 || !st.done())
        st.fail("set_standard_digital_out takes an output 0..7 and True or False");
      digital = on ? digital | (1u << int(n)) : digital & ~(1u << int(n));
    } else if (word == "set_standard_analog_out") {
      const double n = st.number();
      st.expect(',');
      const double value = st.number();
      st.expect(')');
      if ((n != 0 && n != 1) || value < 0.0 || value > 1.0 || !st.done())
        st.fail("set_standard_analog_out takes an output 0 or 1 and a value within 0..1");
      analog[size_t(n)] = value;
    } else if (word == "set_tcp") {
      if (!program.moves.empty())
        st.fail("set_tcp after the first move is not read");
      if (!st.take('p'))
        st.fail("set_tcp takes a pose p[...]");
      program.tcp = poseOf(st.six());
      st.expect(')');
    } else if (word == "set_payload" || word == "sleep" || word == "sync" || word == "textmsg") {
      while (!st.take(')')) {
        st.skipArgument();
        st.take(',');
      }
    } else {
      st.fail("unsupported statement '" + std::string(word) + "'");
    }
  }
  if (inFunction)
    throw Error("the def block has no 'end'", file);
  if (functionDone && !called)
    throw Error("the program's function " + function + "() is never called", file);
  return program;
}

} // namespace accrete::core
