// SPDX-License-Identifier: MIT
// The run folder's reader for Python (io/run_folder.hpp): trajectory.bin
// into numpy arrays that Python owns (perimeter.read_trajectory wraps it).
#include <cstring>

#include "common.hpp"
#include "perimeter/io/run_folder.hpp"

namespace perimeter::python {

namespace {

// (t (F,), step (F,) uint64, ids (N,) int32, data (F, N, 11)), every array
// freshly allocated and writable; errors are InputError naming the file.
py::tuple read_trajectory_bin(const std::string& path) {
  io::TrajectoryBinReader reader(path);
  const auto f = static_cast<py::ssize_t>(reader.frames());
  const auto n = static_cast<py::ssize_t>(reader.robots());
  constexpr auto fields = static_cast<py::ssize_t>(io::run_folder::kTrajectoryFields);
  py::array_t<double> t(f);
  py::array_t<std::uint64_t> step(f);
  py::array_t<std::int32_t> ids(n);
  py::array_t<double> data({f, n, fields});
  std::memcpy(ids.mutable_data(), reader.ids().data(), static_cast<std::size_t>(n) * sizeof(std::int32_t));
  io::TrajectoryFrame frame;
  double* out = data.mutable_data();
  for (py::ssize_t k = 0; k < f; ++k) {
    reader.read_frame(static_cast<std::size_t>(k), frame);
    t.mutable_data()[k] = frame.t;
    step.mutable_data()[k] = frame.step;
    std::memcpy(out + k * n * fields, frame.values.data(), frame.values.size() * sizeof(double));
  }
  return py::make_tuple(t, step, ids, data);
}

}  // namespace

void bind_run_folder(py::module_& m) {
  m.def("_read_trajectory_bin", &read_trajectory_bin, py::arg("path"),
        "trajectory.bin read by the C++ reader (io::TrajectoryBinReader): (t, step, ids, data (F, N, 11)), "
        "writable arrays. perimeter.read_trajectory wraps it.");
  py::module_ schema = m.def_submodule("_run_folder", "The run folder's schema (io/run_folder_schema.hpp).");
  py::list fields;
  for (const char* f : io::run_folder::kTrajectoryFieldNames) fields.append(f);
  schema.attr("TRAJECTORY_FIELDS") = py::tuple(fields);
  schema.attr("TRAJECTORY_BIN") = io::run_folder::kTrajectoryBin;
  schema.attr("TRAJECTORY_CSV") = io::run_folder::kTrajectoryCsv;
  schema.attr("MODULATION_STATE_CSV") = io::run_folder::kModulationStateCsv;
}

}  // namespace perimeter::python
