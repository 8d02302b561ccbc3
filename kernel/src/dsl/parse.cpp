// ANTLR4 parse tree -> AST for one world file. Syntax errors are collected by
// a custom error listener into the DiagnosticSink, rewritten to read like a
// compiler's ("unexpected 'x'; expected a name") with a "did you mean" for a
// misspelt keyword.

#include <antlr4-runtime.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <set>

#include "SemapWorldLexer.h"
#include "SemapWorldParser.h"
#include "ast.hpp"
#include "semap/core/text.hpp"

namespace semap::dsl::ast {
namespace {

constexpr size_t kNoToken = static_cast<size_t>(-1);  // index of a token the parser conjured

using P = semap_dsl_gen::SemapWorldParser;

std::string quoteToken(const std::string& text) {
  if (text == "<EOF>") return "end of file";
  std::string t = text;
  if (t.size() > 40) t = t.substr(0, 37) + "...";
  for (auto& c : t)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return "'" + t + "'";
}

/// A readable name for a token type: 'room' for keywords, "a name" for ID, ...
std::string describeTokenType(const antlr4::dfa::Vocabulary& vocabulary, size_t type) {
  if (type == antlr4::Token::EOF) return "end of file";
  std::string literal = vocabulary.getLiteralName(type);
  if (!literal.empty()) return literal;
  std::string symbolic = vocabulary.getSymbolicName(type);
  if (symbolic == "ID") return "a name";
  if (symbolic == "NUMBER") return "a number";
  if (symbolic == "STRING") return "a string";
  if (symbolic == "KNOWLEDGE" || symbolic == "UNCLOSED_KNOWLEDGE") return "'knowledge { ... }'";
  return symbolic;
}

/// The generated lexer, which matches `knowledge {` only; this reads the
/// ProbLog text that follows up to the matching '}' the way ProbLog reads it
/// (comments, quoted atoms, strings and 0'c character codes hide braces), so
/// the token holds the whole block (UNCLOSED_KNOWLEDGE when it never closes).
class WorldLexer : public semap_dsl_gen::SemapWorldLexer {
 public:
  using SemapWorldLexer::SemapWorldLexer;

  /// Where a quote or comment that ran to the end of the file was opened (line 0: none).
  struct Open {
    size_t line = 0, column = 0;
    std::string what;
  };
  Open unclosed;

  antlr4::Token* emit() override {
    if (type == KNOWLEDGE) readKnowledge();
    return SemapWorldLexer::emit();
  }

 private:
  static constexpr size_t kEof = antlr4::IntStream::EOF;

  size_t la(ssize_t k) { return _input->LA(k); }
  void next() { getInterpreter<antlr4::atn::LexerATNSimulator>()->consume(_input); }
  void opened(const std::string& what) {
    unclosed = {getLine(), getCharPositionInLine() + 1, what};
  }

  void readKnowledge() {
    int depth = 1;
    size_t prev = '{';
    for (;;) {
      size_t c = la(1);
      if (c == kEof) break;
      if (c == '%') {
        while (la(1) != kEof && la(1) != '\n') next();
        prev = ' ';
        continue;
      }
      if (c == '/' && la(2) == '*') {
        opened("the comment '/*'");
        next();
        next();
        while (la(1) != kEof && !(la(1) == '*' && la(2) == '/')) next();
        if (la(1) == kEof) return setUnclosed();
        next();
        next();
        unclosed = {};
        prev = ' ';
        continue;
      }
      if (c == '\'' || c == '"' || c == '`') {
        opened(c == '\'' ? "the quoted atom" : "the string");
        next();
        for (;;) {
          size_t q = la(1);
          if (q == kEof) return setUnclosed();
          next();
          if (q == '\\') {
            if (la(1) == 'x') {  // \x41\: hex digits, then an optional backslash
              next();
              while (la(1) < 0x80 && std::isxdigit(static_cast<int>(la(1)))) next();
              if (la(1) == '\\') next();
            } else if (la(1) != kEof) {
              next();
            }
          } else if (q == c) {
            if (la(1) != c) break;
            next();  // a doubled quote stands for itself
          }
        }
        unclosed = {};
        prev = c;
        continue;
      }
      const bool alnum = prev < 0x80 && (std::isalnum(static_cast<int>(prev)) || prev == '_');
      if (c == '0' && la(2) == '\'' && !alnum) {  // 0'c: the character code of c
        next();
        next();
        size_t ch = la(1);
        if (ch == '\\' || (ch == '\'' && la(2) == '\'')) next();
        if (la(1) != kEof) next();
        prev = '0';
        continue;
      }
      next();
      prev = c;
      if (c == '{') ++depth;
      if (c == '}' && --depth == 0) return;
    }
    setUnclosed();
  }
  void setUnclosed() { type = semap_dsl_gen::SemapWorldParser::UNCLOSED_KNOWLEDGE; }
};

class CollectingListener : public antlr4::BaseErrorListener {
 public:
  CollectingListener(const SourceBuffer& source, DiagnosticSink& sink) : source_(source), sink_(sink) {}

  void syntaxError(antlr4::Recognizer* recognizer, antlr4::Token* offending, size_t line, size_t charPositionInLine,
                   const std::string& msg, std::exception_ptr) override {
    ++count;
    if (offending && offending->getTokenIndex() != kNoToken) errorTokens.push_back(offending->getTokenIndex());
    // past what the sink keeps, count only: phrasing each error of a file of
    // garbage (its expected tokens, a "did you mean") is most of the time
    if (sink_.errorCount() >= DiagnosticSink::kKeptErrors) {
      sink_.error({source_.name(), static_cast<int>(line), static_cast<int>(charPositionInLine) + 1, 1}, "");
      return;
    }
    SourceLocation loc{source_.name(), static_cast<int>(line), static_cast<int>(charPositionInLine) + 1, 1};
    auto* parser = dynamic_cast<antlr4::Parser*>(recognizer);
    if (!parser) {  // lexer
      std::string text = msg;
      const std::string prefix = "token recognition error at: ";
      if (text.rfind(prefix, 0) == 0) text = text.substr(prefix.size());
      if (!text.empty() && text.front() == '\'') text = text.substr(1, text.size() >= 2 ? text.size() - 2 : 0);
      if (!text.empty() && text[0] == '"')
        sink_.error(loc, "unterminated string", "close it with '\"' on the same line");
      else if (text.rfind("/*", 0) == 0)
        sink_.error(loc, "unterminated comment", "close it with '*/'");
      else {
        // the whole UTF-8 sequence of the character, never a lone lead byte
        const unsigned char lead = text.empty() ? 0 : static_cast<unsigned char>(text[0]);
        const size_t length = lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : lead >= 0xC0 ? 2 : 1;
        sink_.error(loc, "unexpected character " + quoteToken(text.substr(0, length)),
                    lead >= 0x80 ? "names are ASCII letters, digits and '_' (write the name without accents)"
                                 : "names are letters, digits and '_'; comments start with '//' or '#'");
      }
      return;
    }
    // an error at the end of the file after another one is its consequence
    if (offending && offending->getType() == antlr4::Token::EOF && count > 1) return;
    std::string got = offending ? offending->getText() : "";
    if (offending) loc.length = std::max<int>(1, static_cast<int>(got.size()));
    if (offending && offending->getType() == antlr4::Token::EOF) loc.length = 1;
    const auto& vocabulary = parser->getVocabulary();

    // the tokens the parser would have accepted here
    std::vector<std::string> expected;
    std::vector<std::string> keywords;
    bool expectsName = false;
    try {
      antlr4::misc::IntervalSet set = parser->getExpectedTokens();
      for (size_t t : set.toList()) {
        std::string d = describeTokenType(vocabulary, t);
        if (d == "a name") expectsName = true;
        expected.push_back(d);
        std::string lit = vocabulary.getLiteralName(t);
        if (lit.size() > 2) keywords.push_back(lit.substr(1, lit.size() - 2));
      }
    } catch (...) {
    }
    std::sort(expected.begin(), expected.end());
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());

    std::string message;
    std::string hint;
    // A block's '}' forgotten: the next statement's keyword arrives where a
    // setting or the '}' was expected.
    const bool closesBlock = std::find(expected.begin(), expected.end(), "'}'") != expected.end();
    bool startsStatement = false;
    if (closesBlock && offending && offending->getType() != antlr4::Token::EOF) {
      const antlr4::atn::ATN& atn = parser->getATN();
      startsStatement = atn.nextTokens(atn.ruleToStartState[P::RuleStatement]).contains(offending->getType());
    }
    if (startsStatement) {
      message = "missing '}' before " + quoteToken(got);
      hint = "close the block before the next statement";
      sink_.error(loc, message, hint);
      return;
    }
    if (msg.rfind("missing ", 0) == 0 && !expected.empty()) {
      std::string what = "token";
      if (expected.size() <= 3) {
        what.clear();
        for (size_t i = 0; i < expected.size(); ++i)
          what += (i == 0 ? "" : (i + 1 == expected.size() ? " or " : ", ")) + expected[i];
      }
      message = "missing " + what + " before " + quoteToken(got);
    } else {
      message = "unexpected " + quoteToken(got);
    }
    if (!expected.empty() && msg.rfind("missing ", 0) != 0) {
      if (expected.size() <= 6) {
        std::string list;
        for (size_t i = 0; i < expected.size(); ++i)
          list += (i == 0 ? "" : (i + 1 == expected.size() ? " or " : ", ")) + expected[i];
        message += "; expected " + list;
      } else if (parser->getContext() && dynamic_cast<P::FileContext*>(parser->getContext())) {
        message += "; expected a statement (room, placement, door, object, robot, sensor, scenario, ...)";
      } else {
        message += "; expected one of " + std::to_string(expected.size()) + " keywords";
        std::string list;
        for (size_t i = 0; i < expected.size(); ++i) list += (i ? ", " : "") + expected[i];
        hint = "here: " + list;
      }
    }
    if (offending && offending->getType() == P::ID) {
      std::string guess = closestMatch(got, keywords);
      if (!guess.empty()) hint = "did you mean '" + guess + "'?";
    } else if (got == "%" || got == "per") {
      hint = "a number takes one unit, e.g. '0.01 per step' or '5 %', not two";
    } else if (offending && expectsName && !got.empty() && std::isalpha(static_cast<unsigned char>(got[0])) &&
               !vocabulary.getLiteralName(offending->getType()).empty()) {
      hint = quoteToken(got) + " is a keyword and cannot be used as a name";
      // `next to` for the relation next_to: a name split at a keyword
      antlr4::TokenStream* tokens = parser->getTokenStream();
      if (tokens && offending->getTokenIndex() > 0 && offending->getTokenIndex() != kNoToken) {
        antlr4::Token* before = tokens->get(offending->getTokenIndex() - 1);
        if (before && before->getType() == P::ID && before->getLine() == offending->getLine())
          hint += "; did you mean '" + before->getText() + "_" + got + "'?";
        // a keyword opening the next line: the name was forgotten at the end of the last
        if (before && before->getLine() < offending->getLine())
          hint = "the name is missing at the end of line " + std::to_string(before->getLine()) + ", after " +
                 quoteToken(before->getText());
      }
    }
    sink_.error(loc, message, hint);
  }

  int count = 0;
  /// The offending token of each parser error (a missing token inside a set
  /// such as `'at' | 'to'` leaves no trace in the tree, only this).
  std::vector<size_t> errorTokens;

 private:
  const SourceBuffer& source_;
  DiagnosticSink& sink_;
};

/// ANTLR's recovery, except inside a room block: there a token that cannot
/// start a placement (`placment table at (1, 1)`) is reported once and skipped
/// up to the next 'placement' or '}', so the block's later placements stay in
/// the block. The default strategy leaves the block instead, and each later
/// placement is then read as a top-level one and reported again ("expected
/// 'in'"). A token that starts a top-level statement ends the skip, so a block
/// whose '}' is missing still gives "missing '}'" and the file goes on.
class WorldErrorStrategy : public antlr4::DefaultErrorStrategy {
 public:
  void sync(antlr4::Parser* parser) override {
    auto* room = dynamic_cast<P::RoomDeclContext*>(parser->getContext());
    if (!room || !insideBlock(room) || inErrorRecoveryMode(parser)) {
      DefaultErrorStrategy::sync(parser);
      return;
    }
    antlr4::TokenStream* tokens = parser->getTokenStream();
    const antlr4::misc::IntervalSet starters = statementStarters(parser);
    auto stops = [&](size_t type) {
      return type == antlr4::Token::EOF || isBlockToken(parser, type) || starters.contains(type);
    };
    if (stops(tokens->LA(1))) return;  // the generated loop ends the block or reads the placement
    reportUnwantedToken(parser);
    while (!stops(tokens->LA(1))) parser->consume();
  }

  /// A keyword where a name is expected (`room door`), followed by what may
  /// follow the name: the keyword is reported and taken as the (broken)
  /// name, so the statement ends there. ANTLR's own recovery conjured a
  /// missing name and read the keyword as the start of the next statement
  /// (`door room kitchen {`), which gave three more errors on the correct
  /// line after it (audit R). A keyword whose next token does not fit
  /// (`placement p in` + newline + `object mug ...`: a name forgotten) is
  /// left to ANTLR, which reads the next statement whole.
  ///
  /// A name forgotten at the end of a line, before the next statement
  /// (`placement p in` + newline + `object mug ...`): the statement is given
  /// up there, so the next one is read whole (ANTLR deleted the keyword and
  /// took `mug` for the room, then refused `kind`).
  antlr4::Token* recoverInline(antlr4::Parser* parser) override {
    antlr4::TokenStream* tokens = parser->getTokenStream();
    antlr4::Token* current = parser->getCurrentToken();
    const std::string literal = parser->getVocabulary().getLiteralName(current->getType());
    const bool wordKeyword = literal.size() > 2 && std::isalpha(static_cast<unsigned char>(literal[1]));
    const bool expectsName = parser->getExpectedTokens().contains(static_cast<size_t>(P::ID));
    antlr4::Token* previous = tokens->LT(-1);
    if (wordKeyword && expectsName && previous && previous->getLine() < current->getLine()) {
      const antlr4::atn::ATN& atn = parser->getATN();
      if (atn.nextTokens(atn.ruleToStartState[P::RuleStatement]).contains(current->getType()))
        throw antlr4::InputMismatchException(parser);  // reported, then recover() stops at the statement
    }
    if (wordKeyword && expectsName) {
      const antlr4::atn::ATN& atn = parser->getATN();
      antlr4::atn::ATNState* state = atn.states[parser->getState()];
      if (!state->transitions.empty()) {
        const antlr4::misc::IntervalSet after = atn.nextTokens(state->transitions[0]->target, parser->getContext());
        if (after.contains(tokens->LA(2))) {
          antlr4::InputMismatchException e(parser);
          reportError(parser, e);  // the listener says "'door' is a keyword ..."
          parser->consume();       // an error node in the statement: it is broken, the rest is not
          return current;
        }
      }
    }
    return DefaultErrorStrategy::recoverInline(parser);
  }

 private:
  static bool insideBlock(P::RoomDeclContext* room) {
    bool open = false;
    for (auto* child : room->children)
      if (auto* term = dynamic_cast<antlr4::tree::TerminalNode*>(child)) {
        const std::string text = term->getText();
        if (text == "{") open = true;
        if (text == "}") open = false;
      }
    return open;
  }
  static bool isBlockToken(antlr4::Parser* parser, size_t type) {
    const std::string literal = parser->getVocabulary().getLiteralName(type);
    return literal == "'placement'" || literal == "'}'";
  }
  // the tokens a top-level statement can start with
  static antlr4::misc::IntervalSet statementStarters(antlr4::Parser* parser) {
    const antlr4::atn::ATN& atn = parser->getATN();
    return atn.nextTokens(atn.ruleToStartState[P::RuleStatement]);
  }
};

/// True when the subtree holds a syntax error (an error node, a conjured
/// missing token, or a rule that ended in a recognition exception).
bool broken(antlr4::tree::ParseTree* tree) {
  if (!tree) return true;
  if (dynamic_cast<antlr4::tree::ErrorNode*>(tree)) return true;
  if (auto* term = dynamic_cast<antlr4::tree::TerminalNode*>(tree)) {
    auto* tok = term->getSymbol();
    return tok == nullptr || tok->getTokenIndex() == kNoToken;
  }
  if (auto* rule = dynamic_cast<antlr4::ParserRuleContext*>(tree)) {
    if (rule->exception) return true;
  }
  for (auto* child : tree->children)
    if (broken(child)) return true;
  return false;
}

class Builder {
 public:
  Builder(const SourceBuffer& source, DiagnosticSink& sink, WorldLexer::Open unclosed = {},
          const std::vector<size_t>* errorTokens = nullptr)
      : source_(source), sink_(sink), unclosed_(std::move(unclosed)), errorTokens_(errorTokens) {}

  /// Whether a syntax error's offending token lies inside `ctx` after its
  /// first token (an error at its first token belongs to what came before).
  bool errorInside(antlr4::ParserRuleContext* ctx) const {
    if (!errorTokens_ || !ctx || !ctx->getStart() || !ctx->getStop()) return false;
    const size_t first = ctx->getStart()->getTokenIndex(), last = ctx->getStop()->getTokenIndex();
    for (size_t t : *errorTokens_)
      if (t > first && t <= last) return true;
    return false;
  }

  SourceLocation at(antlr4::Token* tok) const {
    SourceLocation loc{source_.name(), 0, 0, 1};
    if (!tok) return loc;
    loc.line = static_cast<int>(tok->getLine());
    loc.column = static_cast<int>(tok->getCharPositionInLine()) + 1;
    loc.length = std::max<int>(1, static_cast<int>(tok->getText().size()));
    return loc;
  }
  SourceLocation at(antlr4::tree::TerminalNode* node) const { return at(node ? node->getSymbol() : nullptr); }
  SourceLocation at(antlr4::ParserRuleContext* ctx) const { return at(ctx ? ctx->getStart() : nullptr); }

  Name name(antlr4::tree::TerminalNode* node) const {
    return node ? Name{node->getText(), at(node)} : Name{};
  }

  Quantity quantity(P::QuantityContext* ctx) const {
    Quantity q;
    q.loc = at(ctx->NUMBER());
    q.text = ctx->NUMBER()->getText();
    q.value = std::strtod(q.text.c_str(), nullptr);
    q.unitLoc = q.loc;
    if (auto* u = ctx->unit()) {
      q.unitLoc = at(u);
      if (u->ID()) {
        q.unit = u->getStart()->getText() == "per" ? "per " + u->ID()->getText() : u->ID()->getText();
      } else if (u->getStop() && u->getStop()->getText() == "step") {
        q.unit = "per step";
      } else {
        q.unit = u->getText();
      }
      if (auto* stop = u->getStop()) {
        if (stop->getLine() == u->getStart()->getLine())
          q.unitLoc.length = static_cast<int>(stop->getCharPositionInLine() + stop->getText().size() -
                                              u->getStart()->getCharPositionInLine());
      }
    }
    return q;
  }

  Point point(P::PointContext* ctx) const {
    auto qs = ctx->quantity();
    Point p;
    p.loc = at(ctx);
    p.x = quantity(qs.at(0));
    p.y = quantity(qs.at(1));
    return p;
  }

  Setting setting(P::SettingContext* ctx) const {
    Setting s;
    auto* key = ctx->settingKey();
    for (size_t i = 0; i < key->children.size(); ++i) s.key += (i ? " " : "") + key->children[i]->getText();
    s.loc = at(key);
    auto* stop = key->getStop();
    if (stop && stop->getLine() == key->getStart()->getLine())
      s.loc.length = static_cast<int>(stop->getCharPositionInLine() + stop->getText().size() -
                                      key->getStart()->getCharPositionInLine());
    s.value = quantity(ctx->quantity());
    return s;
  }

  void statement(P::StatementContext* st, File& f) {
    if (auto* c = st->worldDecl()) {
      f.worldNames.push_back(name(c->ID()));
    return;
    }
    if (auto* c = st->importDecl()) {
      std::string raw = c->STRING()->getText();
      std::string path;
      for (size_t i = 1; i + 1 < raw.size(); ++i) {
        if (raw[i] == '\\' && i + 2 < raw.size()) ++i;
        path += raw[i];
      }
      f.imports.push_back({path, at(c->STRING())});
    return;
    }
    if (auto* c = st->roomDecl()) {
      Room r{name(c->ID())};
      for (auto* p : c->roomPlacement()) f.placements.push_back({name(p->ID()), r.name, point(p->point())});
      f.rooms.push_back(r);
    return;
    }
    if (auto* c = st->placementDecl()) {
      auto ids = c->ID();
      f.placements.push_back({name(ids.at(0)), name(ids.at(1)), point(c->point())});
    return;
    }
    if (auto* c = st->connectionDecl()) {
      Connection k;
      k.kind = c->kind->getText();
      k.loc = at(c->kind);
      auto ids = c->ID();
      k.a = name(ids.at(0));
      k.b = name(ids.at(1));
      if (c->point()) k.at = point(c->point());
      if (c->quantity()) k.length = quantity(c->quantity());
      f.connections.push_back(k);
    return;
    }
    if (auto* c = st->objectDecl()) {
      Object o;
      o.name = name(c->ID());
      for (auto* item : c->objectItem()) {
        std::string head = item->getStart()->getText();
        if (head == "kind") {
          o.kinds.push_back(name(item->ID(0)));
        } else if (head == "volume") {
          o.volumes.push_back(quantity(item->quantity()));
        } else {
          o.restricted = true;
          auto& list = item->where->getText() == "at" ? o.onlyAt : o.onlyIn;
          for (auto* id : item->ID()) list.push_back(name(id));
        }
      }
      f.objects.push_back(o);
    return;
    }
    if (auto* c = st->robotDecl()) {
      Robot r;
      r.loc = at(c);
      if (c->ID()) r.name = name(c->ID());
      for (auto* item : c->robotItem()) {
        std::string head = item->getStart()->getText();
        if (item->setting()) r.settings.push_back(setting(item->setting()));
        else if (head == "start") r.starts.push_back(name(item->ID()));
        else r.grippers.push_back(at(item));
      }
      f.robots.push_back(r);
    return;
    }
    if (auto* c = st->sensorDecl()) {
      Sensor s;
      s.loc = at(c);
      for (auto* set : c->setting()) s.settings.push_back(setting(set));
      f.sensors.push_back(s);
    return;
    }
    if (auto* c = st->partitionsDecl()) {
      PartitionsBy p;
      p.loc = at(c);
      p.partitioner = name(c->ID());
      for (auto* param : c->param()) {
        Param x;
        x.name = name(param->ID());
        std::string v = param->paramValue()->getText();
        if (param->paramValue()->STRING() && v.size() >= 2) v = v.substr(1, v.size() - 2);
        x.value = v;
        x.valueLoc = at(param->paramValue());
        p.params.push_back(x);
      }
      f.partitionsBy.push_back(p);
    return;
    }
    if (auto* c = st->partitionDecl()) {
      auto ids = c->ID();
      Partition p;
      p.name = name(ids.at(0));
      for (size_t i = 1; i < ids.size(); ++i) p.placements.push_back(name(ids[i]));
      f.partitions.push_back(p);
    return;
    }
    if (auto* c = st->beliefDecl()) {
      Belief b;
      b.loc = at(c);
      for (auto* item : c->beliefItem()) {
        std::string head = item->getStart()->getText();
        if (item->setting()) {
          b.settings.push_back(setting(item->setting()));
        } else if (head == "initial") {
          b.initial.push_back(name(item->ID()));
        } else {
          Prior pr;
          pr.object = name(item->ID());
          for (auto* e : item->priorEntry()) pr.entries.push_back({name(e->ID()), quantity(e->quantity())});
          b.priors.push_back(pr);
        }
      }
      f.beliefs.push_back(b);
    return;
    }
    if (auto* c = st->objectiveDecl()) {
      Objective o;
      o.loc = at(c);
      if (auto* t = c->task()) {
        o.task = true;
        auto ids = t->ID();
        o.carried = name(ids.at(0));
        o.relation = name(ids.at(1));
        o.target = name(ids.at(2));
      }
      for (auto* set : c->setting()) o.settings.push_back(setting(set));
      f.objectives.push_back(o);
    return;
    }
    if (auto* c = st->discountDecl()) {
      f.discounts.push_back(quantity(c->quantity()));
    return;
    }
    if (auto* c = st->knowledgeDecl()) {
      auto* tok = c->KNOWLEDGE() ? c->KNOWLEDGE()->getSymbol() : c->UNCLOSED_KNOWLEDGE()->getSymbol();
      std::string text = tok->getText();
      size_t open = text.find('{');
      // location of the first character after '{'
      SourceLocation loc = at(tok);
      loc.length = 1;
      for (size_t i = 0; i <= open && i < text.size(); ++i) {
        if (text[i] == '\n') {
          ++loc.line;
          loc.column = 1;
        } else {
          ++loc.column;
        }
      }
      if (c->UNCLOSED_KNOWLEDGE()) {
        SourceLocation brace = loc;
        brace.column = std::max(1, brace.column - 1);
        std::string hint = "end it with '}' (braces inside must balance)";
        if (unclosed_.line > 0)
          hint = unclosed_.what + " opened at " + std::to_string(unclosed_.line) + ":" +
                 std::to_string(unclosed_.column) + " is not closed, so the block's '}' is inside it";
        sink_.error(brace, "this knowledge block is never closed", hint);
        f.syntaxErrors = true;
        return;
      }
      f.knowledge.push_back({text.substr(open + 1, text.size() - open - 2), loc});
    return;
    }
    if (auto* c = st->scenarioDecl()) {
      Scenario s;
      s.name = name(c->ID());
      for (auto* item : c->scenarioItem()) {
        if (broken(item) || errorInside(item)) continue;  // a syntax error: left out of the checks
        std::string head = item->getStart()->getText();
        if (item->setting()) {
          s.settings.push_back(setting(item->setting()));
          continue;
        }
        std::vector<Locate> list;
        for (auto* l : item->locate()) list.push_back({name(l->ID(0)), name(l->ID(1))});
        if (head == "initially") {
          s.initially.push_back(list);
        } else {
          Scenario::Moves m;
          m.step = quantity(item->quantity());
          m.moves = list;
          m.loc = at(item);
          s.moves.push_back(m);
        }
      }
      f.scenarios.push_back(s);
    }
  }

  /// The name a broken statement declares, when readable.
  static std::string declaredName(P::StatementContext* st) {
    antlr4::tree::TerminalNode* id = nullptr;
    if (auto* room = st->roomDecl()) id = room->ID();
    if (auto* placement = st->placementDecl()) id = placement->ID().empty() ? nullptr : placement->ID(0);
    if (auto* object = st->objectDecl()) id = object->ID();
    if (auto* partition = st->partitionDecl()) id = partition->ID().empty() ? nullptr : partition->ID(0);
    if (auto* scenario = st->scenarioDecl()) id = scenario->ID();
    if (!id || !id->getSymbol() || id->getSymbol()->getTokenIndex() == kNoToken) return {};
    return id->getText();
  }

 private:
  const SourceBuffer& source_;
  DiagnosticSink& sink_;
  WorldLexer::Open unclosed_;
  const std::vector<size_t>* errorTokens_ = nullptr;
};

/// The text with every lone CR (old Mac line ends) made a LF, so that ANTLR,
/// which counts lines at LF only, gives the right lines; the length is kept.
std::string lineFeeds(const std::string& text) {
  std::string out = text;
  for (size_t i = 0; i < out.size(); ++i)
    if (out[i] == '\r' && (i + 1 == out.size() || out[i + 1] != '\n')) out[i] = '\n';
  return out;
}

}  // namespace

ParseResult parse(const SourceBuffer& source, DiagnosticSink& sink) {
  ParseResult result;
  result.file.path = source.name();
  antlr4::ANTLRInputStream input;
  try {
    input.load(lineFeeds(source.text()));
  } catch (const std::exception&) {
    // the runtime decodes UTF-8 and throws on invalid bytes
    size_t line = 1, col = 1;
    const std::string& t = source.text();
    // point at the first byte that is not valid UTF-8: lines and columns (in characters) up to it
    const size_t bad = std::min(firstInvalidUtf8(t), t.size());
    for (size_t i = 0; i < bad; ++i) {
      const auto c = static_cast<unsigned char>(t[i]);
      if (c == '\n' || (c == '\r' && (i + 1 == t.size() || t[i + 1] != '\n'))) {
        ++line;
        col = 1;
      } else if ((c & 0xC0) != 0x80) {
        ++col;
      }
    }
    sink.error({source.name(), static_cast<int>(line), static_cast<int>(col), 1}, "the file is not valid UTF-8 text");
    result.file.syntaxErrors = true;
    return result;
  }
  WorldLexer lexer(&input);
  CollectingListener listener(source, sink);
  lexer.removeErrorListeners();
  lexer.addErrorListener(&listener);
  antlr4::CommonTokenStream tokens(&lexer);
  P parser(&tokens);
  parser.removeErrorListeners();
  parser.addErrorListener(&listener);
  parser.setErrorHandler(std::make_shared<WorldErrorStrategy>());
  P::FileContext* tree = parser.file();
  Builder builder(source, sink, lexer.unclosed, &listener.errorTokens);
  for (auto* st : tree->statement()) {
    if (broken(st)) {
      // rooms in a broken room block still declare their placements' names
      std::string n = Builder::declaredName(st);
      if (!n.empty()) result.brokenNames.push_back(n);
      if (auto* room = st->roomDecl())
        for (auto* p : room->roomPlacement())
          if (p->ID() && p->ID()->getSymbol()->getTokenIndex() != kNoToken)
            result.brokenNames.push_back(p->ID()->getText());
      continue;
    }
    builder.statement(st, result.file);
  }
  if (listener.count > 0) {
    result.file.syntaxErrors = true;
    // A declaring keyword misspelt (`placment sofa at ...`) makes the next
    // name a declaration the tree does not hold, however the parser
    // recovered: keep it known, so no "unknown placement 'sofa'" follows.
    static const std::vector<std::string> declaring{"room", "placement", "object", "partition", "scenario"};
    const size_t n = tokens.size();
    for (size_t i = 0; i + 1 < n; ++i) {
      antlr4::Token* word = tokens.get(i);
      antlr4::Token* next = tokens.get(i + 1);
      if (word->getType() != P::ID || next->getType() != P::ID) continue;
      const std::string text = word->getText();
      for (const auto& k : declaring)
        if (text != k && editDistance(text, k) <= 2 && text.size() + 2 >= k.size()) {
          result.brokenNames.push_back(next->getText());
          break;
        }
    }
  }
  return result;
}

}  // namespace semap::dsl::ast
