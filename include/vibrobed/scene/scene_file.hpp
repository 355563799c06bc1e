// Scene files (TOML) -> SceneDef, with errors that name file, line and key.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::scene {

// Bad input. what() is the full one-line message "FILE:LINE: key 'a.b': reason";
// LINE is 0 when the value came from a default or the command line.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

// A typed scene value as a campaign file gave it (a parsed TOML value): set on
// a SceneDocument as it is, never written back to text and parsed again.
class SceneValue {
 public:
  struct Impl;   // the parsed value (scene library only)
  SceneValue();  // no value (has_value() is false)
  explicit SceneValue(std::shared_ptr<const Impl> impl);
  // The value as TOML text, for messages, the dry run and case identities.
  const std::string& text() const;
  bool has_value() const { return impl_ != nullptr; }
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;  // immutable, so copies share it
};

// A scene document: the parsed TOML tree plus overrides, not yet validated.
class SceneDocument {
 public:
  static SceneDocument FromFile(const std::filesystem::path& file);
  static SceneDocument FromText(std::string_view text, std::string_view source_name);
  SceneDocument(const SceneDocument&);
  SceneDocument& operator=(const SceneDocument&);
  SceneDocument(SceneDocument&&) noexcept;
  SceneDocument& operator=(SceneDocument&&) noexcept;
  ~SceneDocument();

  // Override "section.key" with a TOML value written as text ("5", "0.5",
  // "true", "\"gear\"", or a bare word taken as a string). origin names where
  // the override came from in error messages, e.g. "--set" or "campaign.toml:12".
  void Set(std::string_view dotted_key, std::string_view value_text, std::string_view origin);

  // The same with a typed value (no text round trip). Throws InputError.
  void Set(std::string_view dotted_key, const SceneValue& value, std::string_view origin);

  // Validate everything and build the definition struct. Throws InputError.
  SceneDef Build() const;

  // Every key converted with its own checks, without the cross-field rules
  // (a campaign checks the bounds of each axis value on this). Throws InputError.
  SceneDef Convert() const;

  const std::string& source_name() const;
  const std::string& text() const;  // the original file text

 private:
  struct Impl;
  explicit SceneDocument(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Convenience: load, apply "section.key=value" overrides, build.
SceneDef LoadScene(const std::filesystem::path& file, const std::vector<std::string>& overrides);

}  // namespace vibrobed::scene
