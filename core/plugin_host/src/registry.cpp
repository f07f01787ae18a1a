#include <onsac/config/suggest.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <elf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

namespace onsac::host {
namespace fs = std::filesystem;

const char* kind_name(uint32_t kind) noexcept {
  switch (kind) {
    case ONSAC_PLUGIN_ENVIRONMENT:
      return "environment";
    case ONSAC_PLUGIN_OPTIMIZER:
      return "optimizer";
    default:
      return "unknown";
  }
}

namespace {

// Every library the host ever loaded stays mapped until the process exits: engines keep global
// state (MuJoCo's plugin table, ODE's dInitODE2) whose teardown order we do not control, and an
// object's deleter may still point into its library. Deliberately leaked, never destroyed.
std::vector<std::shared_ptr<boost::dll::shared_library>>& keep_alive() {
  static auto* libraries = new std::vector<std::shared_ptr<boost::dll::shared_library>>();
  return *libraries;
}
std::mutex& keep_alive_mutex() {
  static std::mutex m;
  return m;
}

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t end = std::min(s.find(sep, start), s.size());
    std::string item(s.substr(start, end - start));
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(std::move(item));
    start = end + 1;
  }
  return out;
}

bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

std::string layout_text(onsac_layout l) {
  return std::to_string(l.size) + " bytes, alignment " + std::to_string(l.align);
}

// Checks that a plugin's parameter list is usable; a plugin bug is reported like an ABI mismatch.
std::string check_params(const onsac_plugin_info& info) {
  if (info.param_count > 0 && info.params == nullptr) return "declares parameters but no list";
  std::set<std::string> seen;
  for (size_t i = 0; i < info.param_count; ++i) {
    const onsac_param_spec& p = info.params[i];
    const std::string name = p.name ? p.name : "";
    if (name.empty()) return "parameter " + std::to_string(i) + " has no name";
    if (!seen.insert(name).second) return "parameter '" + name + "' is declared twice";
    if (name == "plugin") return "parameter name 'plugin' is reserved for the plugin selector";
    switch (p.type) {
      case ONSAC_PARAM_FLOAT:
      case ONSAC_PARAM_INT: {
        const double d = p.default_number;
        const bool lo_ok =
            (p.flags & ONSAC_PARAM_MIN_EXCLUSIVE) ? d > p.min_value : d >= p.min_value;
        const bool hi_ok =
            (p.flags & ONSAC_PARAM_MAX_EXCLUSIVE) ? d < p.max_value : d <= p.max_value;
        if (!lo_ok || !hi_ok)
          return "the default of parameter '" + name + "' lies outside its own range";
        if (p.type == ONSAC_PARAM_INT && d != std::floor(d))
          return "the default of integer parameter '" + name + "' is not an integer";
        break;
      }
      case ONSAC_PARAM_BOOL:
        break;
      case ONSAC_PARAM_STRING:
        if (p.choices && p.default_string) {
          const auto choices = split(p.choices, '|');
          if (std::find(choices.begin(), choices.end(), std::string(p.default_string)) ==
              choices.end())
            return "the default of parameter '" + name + "' is not one of its choices";
        }
        break;
      default:
        return "parameter '" + name + "' has unknown type " + std::to_string(p.type);
    }
  }
  return {};
}

// A candidate file read as this host's kind of ELF (64-bit, little-endian): its size, its header,
// and byte ranges that are checked against the size before anything is allocated or read.
struct ElfFile {
  std::ifstream in;
  std::uint64_t size = 0;
  Elf64_Ehdr eh{};
  bool elf = false;         // a whole header of this host's kind (others are left to dlopen)
  bool cut_header = false;  // starts as an ELF file but ends inside its header

  explicit ElfFile(const fs::path& file) : in(file, std::ios::binary | std::ios::ate) {
    if (!in) return;
    size = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    if (!in.read(reinterpret_cast<char*>(&eh), sizeof eh)) {
      cut_header = size >= SELFMAG && std::memcmp(&eh, ELFMAG, SELFMAG) == 0;
      return;
    }
    elf = std::memcmp(eh.e_ident, ELFMAG, SELFMAG) == 0 && eh.e_ident[EI_CLASS] == ELFCLASS64 &&
          eh.e_ident[EI_DATA] == ELFDATA2LSB;
  }
  bool inside(std::uint64_t off, std::uint64_t n) const { return off <= size && n <= size - off; }
  // n bytes from off; empty when they are not all inside the file.
  std::string read(std::uint64_t off, std::uint64_t n) {
    std::string bytes;
    if (!inside(off, n)) return bytes;
    bytes.assign(n, '\0');
    in.clear();
    in.seekg(static_cast<std::streamoff>(off));
    if (!in.read(bytes.data(), static_cast<std::streamsize>(n))) bytes.clear();
    return bytes;
  }
};

// A file whose headers promise more bytes than it has (a truncated copy, an interrupted
// download or build) must never reach dlopen: mapping past its end kills the process with SIGBUS
// before any message. Checks the program and section header tables and that every loadable
// segment lies inside the file. Returns the reason, or "" when the file looks whole.
std::string truncated_elf(ElfFile& f) {
  if (f.cut_header)
    return "truncated: " + std::to_string(f.size) + " bytes, not even a whole ELF header";
  if (!f.elf) return {};
  const auto past_end = [&](std::uint64_t off, std::uint64_t n, const char* what) {
    if (f.inside(off, n)) return std::string();
    return "truncated: its " + std::string(what) + " (" + std::to_string(n) + " bytes from byte " +
           std::to_string(off) + ") lies beyond its end: the file has " + std::to_string(f.size) +
           " bytes";
  };
  const Elf64_Ehdr& eh = f.eh;
  const std::uint64_t ph_bytes = std::uint64_t{eh.e_phnum} * eh.e_phentsize;
  if (auto r = past_end(eh.e_phoff, ph_bytes, "program header table"); !r.empty()) return r;
  if (eh.e_shoff != 0)
    if (auto r = past_end(eh.e_shoff, std::uint64_t{eh.e_shnum} * eh.e_shentsize,
                          "section header table");
        !r.empty())
      return r;
  if (eh.e_phentsize != sizeof(Elf64_Phdr)) return {};
  const std::string table = f.read(eh.e_phoff, ph_bytes);
  for (std::size_t off = 0; off + sizeof(Elf64_Phdr) <= table.size(); off += sizeof(Elf64_Phdr)) {
    Elf64_Phdr ph;
    std::memcpy(&ph, table.data() + off, sizeof ph);
    if (ph.p_type != PT_LOAD) continue;
    if (auto r = past_end(ph.p_offset, ph.p_filesz, "loadable segment"); !r.empty()) return r;
  }
  return {};
}

// Whether the file's dynamic symbol table defines `symbol`: 1 yes, 0 no, -1 cannot tell (another
// kind of ELF, no section headers). A library that is not a plugin is then refused without being
// loaded, so its constructors never run (a search path may name a directory of other libraries).
int elf_defines(ElfFile& f, const char* symbol) {
  const Elf64_Ehdr& eh = f.eh;
  if (!f.elf || eh.e_shoff == 0 || eh.e_shentsize != sizeof(Elf64_Shdr) || eh.e_shnum == 0)
    return -1;
  const std::string table = f.read(eh.e_shoff, std::uint64_t{eh.e_shnum} * sizeof(Elf64_Shdr));
  if (table.empty()) return -1;
  const auto section = [&](std::size_t k) {
    Elf64_Shdr h;
    std::memcpy(&h, table.data() + k * sizeof h, sizeof h);
    return h;
  };
  bool any = false;
  for (std::size_t k = 0; k < eh.e_shnum; ++k) {
    const Elf64_Shdr h = section(k);
    if (h.sh_type != SHT_DYNSYM || h.sh_entsize != sizeof(Elf64_Sym) || h.sh_link >= eh.e_shnum)
      continue;
    any = true;
    const Elf64_Shdr strtab = section(h.sh_link);
    const std::string syms = f.read(h.sh_offset, h.sh_size),
                      names = f.read(strtab.sh_offset, strtab.sh_size);
    if (syms.empty() || names.empty()) return -1;  // sizes beyond the file: a corrupt table
    for (std::size_t off = 0; off + sizeof(Elf64_Sym) <= syms.size(); off += sizeof(Elf64_Sym)) {
      Elf64_Sym sym;
      std::memcpy(&sym, syms.data() + off, sizeof sym);
      if (sym.st_shndx == SHN_UNDEF || sym.st_name >= names.size()) continue;
      if (std::strcmp(names.c_str() + sym.st_name, symbol) == 0) return 1;
    }
  }
  return any ? 0 : -1;
}

// Boost.DLL appends the errno of the failed call to dlopen's own message; after dlopen that is a
// leftover (often "Bad file descriptor") that only confuses.
std::string load_error(std::string what) {
  for (const std::string_view tail : {": Bad file descriptor", ": Success"})
    if (what.ends_with(tail)) what.erase(what.size() - tail.size());
  return what;
}

}  // namespace

bool PluginDescriptor::has_capability(std::string_view capability) const noexcept {
  return std::find(capabilities.begin(), capabilities.end(), capability) != capabilities.end();
}

std::vector<SearchDir> search_path(std::span<const fs::path> first, std::string_view origin) {
  std::vector<SearchDir> dirs;
  for (const auto& p : first) dirs.push_back({p, std::string(origin)});
  if (const char* env = std::getenv("ONSAC_PLUGIN_PATH"))
    for (const auto& p : split(env, ':')) dirs.push_back({fs::path(p), "ONSAC_PLUGIN_PATH"});
  const fs::path exe_dir = fs::path(boost::dll::program_location().string()).parent_path();
  dirs.push_back({(exe_dir / ".." / "plugins").lexically_normal(), "build tree"});
  dirs.push_back(
      {(exe_dir / ".." / "lib" / "onsac" / "plugins").lexically_normal(), "install tree"});
  return dirs;
}

PluginDescriptor inspect(const fs::path& file) {
  const std::string where = file.string();
  ElfFile elf(file);
  if (const std::string t = truncated_elf(elf); !t.empty())
    throw PluginError(where + ": cannot be loaded: " + t +
                      "; rebuild or reinstall the plugin (or remove the file)");
  const std::string not_a_plugin =
      where + ": not an onsac plugin: it exports no '" ONSAC_PLUGIN_ENTRY_SYMBOL
              "' symbol (define one with ONSAC_PLUGIN from <onsac/plugin_sdk.hpp>)";
  if (elf_defines(elf, ONSAC_PLUGIN_ENTRY_SYMBOL) == 0) throw NotAPlugin(not_a_plugin);
  auto library = std::make_shared<boost::dll::shared_library>();
  try {
    library->load(boost::dll::fs::path(where),
                  boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError(where + ": cannot be loaded: " + load_error(e.what()));
  }
  {
    std::lock_guard lock(keep_alive_mutex());
    keep_alive().push_back(library);
  }
  if (!library->has(ONSAC_PLUGIN_ENTRY_SYMBOL)) throw NotAPlugin(not_a_plugin);
  auto entry = library->get<const onsac_plugin_info*()>(ONSAC_PLUGIN_ENTRY_SYMBOL);
  // The entry function is the plugin's code: an exception out of it must stay this file's
  // rejection, not end the scan (or the process).
  const onsac_plugin_info* info = nullptr;
  try {
    info = entry();
  } catch (const std::exception& e) {
    throw PluginError(where + ": " ONSAC_PLUGIN_ENTRY_SYMBOL " threw: " + e.what() +
                      " (the entry function must only return its record; see ONSAC_PLUGIN in "
                      "<onsac/plugin_sdk.hpp>)");
  } catch (...) {
    throw PluginError(where + ": " ONSAC_PLUGIN_ENTRY_SYMBOL
                              " threw a non-standard exception (the entry function must only "
                              "return its record; see ONSAC_PLUGIN in <onsac/plugin_sdk.hpp>)");
  }
  if (info == nullptr)
    throw PluginError(where + ": " ONSAC_PLUGIN_ENTRY_SYMBOL " returned no record");

  // abi_version and info_size are the two fields that never move; nothing else is read before
  // they match.
  if (info->abi_version != ONSAC_PLUGIN_ABI_VERSION)
    throw PluginError(where + ": plugin ABI version mismatch: the plugin was built for version " +
                      std::to_string(info->abi_version) + ", this host speaks version " +
                      std::to_string(ONSAC_PLUGIN_ABI_VERSION) +
                      "; rebuild the plugin against this onsac SDK");
  if (info->info_size != sizeof(onsac_plugin_info))
    throw PluginError(where + ": onsac_plugin_info size mismatch: plugin " +
                      std::to_string(info->info_size) + " bytes, host " +
                      std::to_string(sizeof(onsac_plugin_info)) +
                      " bytes; rebuild the plugin against this onsac SDK");
  const std::string compiler = info->compiler ? info->compiler : "";
  if (compiler != ONSAC_COMPILER_ID)
    throw PluginError(where + ": compiler mismatch: the plugin was built with '" + compiler +
                      "', the host with '" ONSAC_COMPILER_ID
                      "'; C++ objects cross the boundary, so both must use the same compiler "
                      "and standard library");
  const auto host_layouts = abi::layouts();
  for (int i = 0; i < ONSAC_LAYOUT_COUNT; ++i) {
    const onsac_layout p = info->layouts[i], h = host_layouts[static_cast<size_t>(i)];
    if (p.size != h.size || p.align != h.align)
      throw PluginError(where + ": layout mismatch of " + abi::layout_name(i) + ": plugin " +
                        layout_text(p) + ", host " + layout_text(h) +
                        "; rebuild the plugin against this onsac SDK");
  }
  if (info->kind != ONSAC_PLUGIN_ENVIRONMENT && info->kind != ONSAC_PLUGIN_OPTIMIZER)
    throw PluginError(where + ": unknown plugin kind " + std::to_string(info->kind));
  const std::string name = info->name ? info->name : "";
  if (!valid_name(name))
    throw PluginError(where + ": invalid plugin name '" + name +
                      "' (use 1-64 characters of a-z, 0-9, '_', '-', '.')");
  if (info->create == nullptr || info->destroy == nullptr)
    throw PluginError(where + ": the record has no create/destroy functions");
  if (const std::string bad = check_params(*info); !bad.empty())
    throw PluginError(where + ": plugin '" + name + "': " + bad);

  PluginDescriptor d;
  d.file = file;
  d.kind = info->kind;
  d.name = name;
  d.version = info->version ? info->version : "";
  d.compiler = compiler;
  d.description = info->description ? info->description : "";
  d.capabilities = split(info->capabilities ? info->capabilities : "", ',');
  d.params = std::span<const onsac_param_spec>(info->params, info->param_count);
  d.info = info;
  d.library = std::move(library);
  return d;
}

void PluginRegistry::scan(std::vector<SearchDir> path) {
  std::set<fs::path> seen_files;
  for (const auto& p : plugins_) seen_files.insert(fs::weakly_canonical(p.file));
  for (const auto& r : rejected_) seen_files.insert(fs::weakly_canonical(r.file));

  for (auto& dir : path) {
    std::vector<fs::path> candidates;
    std::error_code ec;
    if (fs::is_regular_file(dir.path, ec)) {
      candidates.push_back(dir.path);
    } else if (fs::is_directory(dir.path, ec)) {
      for (const auto& entry : fs::directory_iterator(dir.path, ec)) {
        const auto& f = entry.path();
        if (entry.is_regular_file(ec) && f.extension() == ".so") candidates.push_back(f);
      }
      std::sort(candidates.begin(), candidates.end());  // deterministic order within a directory
    }
    searched_.push_back(std::move(dir));
    for (const auto& file : candidates) {
      if (!seen_files.insert(fs::weakly_canonical(file, ec)).second) continue;
      try {
        PluginDescriptor d = inspect(file);
        if (const PluginDescriptor* first = try_find(d.kind, d.name)) {
          rejected_.push_back({file,
                               std::string("shadowed: the ") + kind_name(d.kind) + " plugin '" +
                                   d.name + "' was already found in " + first->file.string(),
                               searched_.back().origin, true});
          continue;
        }
        plugins_.push_back(std::move(d));
      } catch (const PluginError& e) {
        // The message starts with the file name; keep only the reason here.
        std::string reason = e.what();
        const std::string prefix = file.string() + ": ";
        if (reason.rfind(prefix, 0) == 0) reason.erase(0, prefix.size());
        rejected_.push_back({file, std::move(reason), searched_.back().origin, false,
                             dynamic_cast<const NotAPlugin*>(&e) != nullptr});
      } catch (const std::exception& e) {
        // Anything else out of reading or loading one file (e.g. out of memory) is that file's
        // rejection too: the scan goes on.
        rejected_.push_back(
            {file, std::string("cannot be inspected: ") + e.what(), searched_.back().origin});
      }
    }
  }
}

const PluginDescriptor* PluginRegistry::try_find(uint32_t kind,
                                                 std::string_view name) const noexcept {
  for (const auto& p : plugins_)
    if (p.kind == kind && p.name == name) return &p;
  return nullptr;
}

const PluginDescriptor& PluginRegistry::find(uint32_t kind, std::string_view name) const {
  if (const PluginDescriptor* p = try_find(kind, name)) return *p;
  std::vector<std::string> names;
  for (const auto& p : plugins_)
    if (p.kind == kind) names.push_back(p.name);
  std::ostringstream msg;
  msg << "no " << kind_name(kind) << " plugin named '" << name << "'";
  if (auto s = config::suggest(name, names)) msg << "; did you mean '" << *s << "'?";
  msg << "\n  found " << kind_name(kind) << " plugins:";
  if (names.empty()) msg << " none";
  for (const auto& n : names) msg << " " << n;
  msg << "\n  searched:";
  for (const auto& d : searched_) msg << "\n    " << d.path.string() << " (" << d.origin << ")";
  for (const auto& r : rejected_) msg << "\n  rejected " << r.file.string() << ": " << r.reason;
  msg << "\n  hint: add the plugin's directory to [plugins] path in the config or to "
         "ONSAC_PLUGIN_PATH; `onsac plugins` lists what is found";
  throw PluginError(msg.str());
}

namespace detail {

void* create_raw(const PluginDescriptor& plugin, uint32_t expected_kind,
                 const onsac_create_request& request) {
  if (plugin.info == nullptr) throw PluginError("create: empty plugin descriptor");
  if (plugin.kind != expected_kind)
    throw PluginError(plugin.file.string() + ": plugin '" + plugin.name + "' is a " +
                      kind_name(plugin.kind) + " plugin, not a " + kind_name(expected_kind) +
                      " plugin");
  char error[1024] = {0};
  void* object = plugin.info->create(&request, error, sizeof error);
  if (object == nullptr)
    throw PluginError(plugin.file.string() + ": plugin '" + plugin.name +
                      "' failed to create its object: " + (error[0] ? error : "no reason given"));
  return object;
}

}  // namespace detail
}  // namespace onsac::host
