#include "fleet/http/operator_tokens.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fleet::http {
namespace {

bool name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == '-' || c == '@';
}

// Compares in time that does not depend on where the strings differ.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() != b.size();
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// The operator whose token `presented` is, or nullptr; looks at every entry.
const OperatorToken* holder(const std::vector<OperatorToken>& all, const std::string& presented) {
  const OperatorToken* found = nullptr;
  for (const OperatorToken& t : all)
    if (same_secret(t.token, presented) && !found) found = &t;
  return found;
}

bool read_file(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  text = s.str();
  return !in.bad();
}

}  // namespace

const char* refusal_label(Refusal r) {
  switch (r) {
    case Refusal::None: return "none";
    case Refusal::NoToken: return "no_token";
    case Refusal::WrongToken: return "wrong_token";
    case Refusal::RevokedToken: return "revoked_token";
    case Refusal::TokensFileUnusable: return "tokens_file_unusable";
  }
  return "unknown";
}

std::vector<OperatorToken> parse_operator_tokens(const std::string& text, const std::string& source) {
  std::vector<OperatorToken> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string where = source + ", line " + std::to_string(n) + ": ";
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream fields(line);
    std::string name, token, extra;
    if (!(fields >> name) || name[0] == '#') continue;
    if (!(fields >> token)) throw std::invalid_argument(where + "expected 'NAME TOKEN', got only '" + name.substr(0, 64) + "'");
    if (fields >> extra) throw std::invalid_argument(where + "expected 'NAME TOKEN', got more than two fields");
    if (name.size() > 64)
      throw std::invalid_argument(where + "the operator's name must have 1-64 characters of A-Z a-z 0-9 _ . - @");
    for (char c : name)
      if (!name_char(c))
        throw std::invalid_argument(where + "the operator's name must have 1-64 characters of A-Z a-z 0-9 _ . - @");
    if (token.size() < 16 || token.size() > 256)
      throw std::invalid_argument(where + "the token of '" + name + "' must have 16-256 characters, it has " +
                                  std::to_string(token.size()));
    for (char c : token)
      if (c < 0x21 || c > 0x7e)
        throw std::invalid_argument(where + "the token of '" + name + "' must be printable ASCII without blanks");
    for (const OperatorToken& o : out) {
      if (o.name == name) throw std::invalid_argument(where + "the operator '" + name + "' is given twice");
      if (o.token == token)
        throw std::invalid_argument(where + "'" + name + "' has the token of '" + o.name + "': one token per operator");
    }
    out.push_back({name, token});
  }
  return out;
}

std::unique_ptr<OperatorTokens> OperatorTokens::fixed(std::string name, std::string token) {
  std::unique_ptr<OperatorTokens> t(new OperatorTokens());
  t->current_.push_back({std::move(name), std::move(token)});
  return t;
}

std::unique_ptr<OperatorTokens> OperatorTokens::from_file(std::string path) {
  std::unique_ptr<OperatorTokens> t(new OperatorTokens());
  t->path_ = std::move(path);
  std::string text;
  if (!read_file(t->path_, text)) throw std::runtime_error("--http-tokens " + t->path_ + ": cannot be read");
  try {
    t->current_ = parse_operator_tokens(text, "--http-tokens " + t->path_);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (t->current_.empty()) throw std::runtime_error("--http-tokens " + t->path_ + ": no operator in it ('NAME TOKEN' lines)");
  t->text_ = std::move(text);
  return t;
}

void OperatorTokens::reload() {
  std::string text;
  if (!read_file(path_, text)) {
    const std::string why = "the daemon's tokens file cannot be read";
    if (unusable_ != why) change_ = "the tokens file " + path_ + " cannot be read: every token is refused until it can";
    unusable_ = why;
    text_.clear();
    return;
  }
  if (text == text_ && unusable_.empty()) return;
  std::vector<OperatorToken> next;
  try {
    next = parse_operator_tokens(text, "the tokens file " + path_);
  } catch (const std::invalid_argument& e) {
    if (text != text_ || unusable_.empty()) change_ = std::string(e.what()) + ": every token is refused until it is fixed";
    unusable_ = "the daemon's tokens file is malformed";
    text_ = std::move(text);
    return;
  }
  std::string added, gone;
  for (const OperatorToken& o : current_)
    if (!holder(next, o.token)) {
      gone += (gone.empty() ? "" : ", ") + o.name;
      if (!holder(revoked_, o.token)) revoked_.push_back(o);
    }
  for (const OperatorToken& o : next)
    if (!holder(current_, o.token)) added += (added.empty() ? "" : ", ") + o.name;
  // A token put back in the file is valid again.
  for (auto it = revoked_.begin(); it != revoked_.end();) it = holder(next, it->token) ? revoked_.erase(it) : it + 1;
  change_ = "the tokens file " + path_ + " changed: " + std::to_string(next.size()) + " operators" +
            (added.empty() ? "" : "; new tokens: " + added) + (gone.empty() ? "" : "; revoked: " + gone);
  if (!unusable_.empty()) change_ += " (usable again)";
  unusable_.clear();
  current_ = std::move(next);
  text_ = std::move(text);
}

OperatorTokens::Verdict OperatorTokens::check(const std::string& presented) {
  std::lock_guard<std::mutex> lock(m_);
  if (!path_.empty()) reload();
  Verdict v;
  if (presented.empty()) {
    v.refusal = Refusal::NoToken;
    v.reason = "no token: header 'Authorization: Bearer TOKEN'";
    return v;
  }
  if (!unusable_.empty()) {
    v.refusal = Refusal::TokensFileUnusable;
    v.reason = unusable_ + ": every token is refused until it is fixed";
    return v;
  }
  if (const OperatorToken* o = holder(current_, presented)) {
    v.operator_name = o->name;
    return v;
  }
  if (const OperatorToken* o = holder(revoked_, presented)) {
    v.refusal = Refusal::RevokedToken;
    v.operator_name = o->name;
    v.reason = "this token was revoked";
    return v;
  }
  v.refusal = Refusal::WrongToken;
  v.reason = "wrong token";
  return v;
}

std::size_t OperatorTokens::operators() const {
  std::lock_guard<std::mutex> lock(m_);
  return unusable_.empty() ? current_.size() : 0;
}

std::string OperatorTokens::take_change() {
  std::lock_guard<std::mutex> lock(m_);
  std::string c;
  c.swap(change_);
  return c;
}

}  // namespace fleet::http
