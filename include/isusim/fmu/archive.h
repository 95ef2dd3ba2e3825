// The FMU archive (docs/fmu.md): modelDescription.xml for FMI 3.0 or 2.0
// co-simulation, the shared library under binaries/<platform>/, the resolved
// configuration under resources/, zipped (stored, uncompressed: the standard
// allows it and the archive stays byte-for-byte reproducible).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/fmu/variables.h"

namespace isusim::fmu {

/// The model identifier: the binary is binaries/<platform>/isusim.so.
inline constexpr std::string_view kModelIdentifier = "isusim";
/// The configuration inside the archive.
inline constexpr std::string_view kResourceConfig = "config.toml";

/// binaries/ folder of this platform for an FMI version: x86_64-linux (3), linux64 (2).
std::string platform_folder(int fmi_version);

/// The configuration the FMU carries: `cfg` without the keys of a prescribed
/// motion (the master moves the wheel), as TOML that resolves alike.
std::string resources_toml(const config::Config& cfg);

/// A GUID-shaped digest of the resources configuration: the archive's
/// instantiationToken (FMI 3) or guid (FMI 2); the binary compares it with
/// the configuration it reads at instantiation.
std::string instantiation_token(std::string_view config_toml);

/// modelDescription.xml for the variables, FMI version 2 or 3.
std::string model_description_xml(const std::vector<Variable>& variables, int fmi_version, std::string_view token,
                                  std::string_view tool_version);

/// A file of a zip archive.
struct ZipEntry {
  std::string name;
  std::vector<std::uint8_t> data;
};
/// The zip archive of the entries, stored without compression, with CRC-32
/// and fixed (1980-01-01) times.
std::vector<std::uint8_t> stored_zip(const std::vector<ZipEntry>& entries);
/// CRC-32 (ISO 3309, the zip and PNG checksum) of bytes.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

/// The complete FMU archive for a configuration. `binary_path`: the FMU's
/// shared library (find_fmu_binary()).
/// @throws InputError if the configuration does not resolve, FmuError-like
///         InputError if the binary cannot be read, or fmi_version is not 2 or 3.
std::vector<std::uint8_t> build_fmu(const config::Config& cfg, int fmi_version, const std::string& binary_path,
                                    std::string_view tool_version);

/// The FMU's shared library: $ISUSIM_FMU_BINARY if set, else beside an
/// installed program (<prefix>/lib/isusim/isusim-fmu.so), else the build
/// tree's. `program_dir`: the directory of the running program or extension.
/// @throws InputError naming the places looked at if none exists.
std::string find_fmu_binary(const std::string& program_dir);

}  // namespace isusim::fmu
