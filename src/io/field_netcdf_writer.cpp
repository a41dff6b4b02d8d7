#include "io/field_netcdf_writer.h"

#include <fmt/format.h>
#include <netcdf.h>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/atomic_file.h"

namespace auvtrack {

namespace {

// An open NetCDF file being written; closed (not committed) on destruction.
class NcWriter {
 public:
  NcWriter(std::filesystem::path path, const std::filesystem::path& target)
      : path_(std::move(path)), target_(target) {
    check(nc_create(path_.c_str(), NC_CLOBBER | NC_64BIT_OFFSET, &id_), "cannot create");
  }
  ~NcWriter() {
    if (id_ >= 0) nc_close(id_);
  }
  NcWriter(const NcWriter&) = delete;
  NcWriter& operator=(const NcWriter&) = delete;

  void check(int status, std::string_view what) const {
    if (status != NC_NOERR) {
      throw std::runtime_error(
          fmt::format("{}: {}: {}", target_.string(), what, nc_strerror(status)));
    }
  }
  int dimension(const char* name, std::size_t length) {
    int dim = -1;
    check(nc_def_dim(id_, name, length, &dim), fmt::format("defining dimension {}", name));
    return dim;
  }
  int variable(const char* name, std::initializer_list<int> dims) {
    const std::vector<int> ids(dims);
    int var = -1;
    check(nc_def_var(id_, name, NC_DOUBLE, static_cast<int>(ids.size()), ids.data(), &var),
          fmt::format("defining variable {}", name));
    return var;
  }
  void text(int var, const char* name, std::string_view value) {
    check(nc_put_att_text(id_, var, name, value.size(), value.data()),
          fmt::format("writing attribute {}", name));
  }
  void put(int var, const std::vector<double>& values) {
    check(nc_put_var_double(id_, var, values.data()), "writing data");
  }
  // values of frame `frame` of a (time, y, x) variable with n × n points per frame.
  void put_frame(int var, std::size_t frame, std::size_t n, const std::vector<double>& values) {
    const std::size_t start[3] = {frame, 0, 0};
    const std::size_t count[3] = {1, n, n};
    check(nc_put_vara_double(id_, var, start, count, values.data()), "writing data");
  }
  void end_definitions() { check(nc_enddef(id_), "writing the header"); }
  void close() {
    const int id = id_;
    id_ = -1;
    check(nc_close(id), "closing");
  }

 private:
  std::filesystem::path path_;
  std::filesystem::path target_;
  int id_ = -1;
};

}  // namespace

void write_field_lattice(const std::filesystem::path& path, const FieldLattice& lattice,
                         const FieldSampler& sample) {
  const std::vector<double>& axis = lattice.axis_m;
  const std::vector<double>& times = lattice.times_s;
  AtomicOutputFile file(path);
  NcWriter nc(file.temp_path(), path);
  const int time_dim = nc.dimension("time", times.size());
  const int y_dim = nc.dimension("y", axis.size());
  const int x_dim = nc.dimension("x", axis.size());
  const int time_var = nc.variable("time", {time_dim});
  nc.text(time_var, "standard_name", "time");
  nc.text(time_var, "long_name", "episode time");
  nc.text(time_var, "units", "seconds since 1970-01-01 00:00:00");
  nc.text(time_var, "calendar", "standard");
  nc.text(time_var, "axis", "T");
  const int y_var = nc.variable("y", {y_dim});
  nc.text(y_var, "standard_name", "projection_y_coordinate");
  nc.text(y_var, "long_name", "y (north) on the arena plane");
  nc.text(y_var, "units", "m");
  nc.text(y_var, "axis", "Y");
  const int x_var = nc.variable("x", {x_dim});
  nc.text(x_var, "standard_name", "projection_x_coordinate");
  nc.text(x_var, "long_name", "x (east) on the arena plane");
  nc.text(x_var, "units", "m");
  nc.text(x_var, "axis", "X");
  const int u_var = nc.variable("u", {time_dim, y_dim, x_dim});
  nc.text(u_var, "standard_name", "eastward_sea_water_velocity");
  nc.text(u_var, "long_name", "current, x component");
  nc.text(u_var, "units", "m s-1");
  const int v_var = nc.variable("v", {time_dim, y_dim, x_dim});
  nc.text(v_var, "standard_name", "northward_sea_water_velocity");
  nc.text(v_var, "long_name", "current, y component");
  nc.text(v_var, "units", "m s-1");
  const int w_var = nc.variable("vorticity", {time_dim, y_dim, x_dim});
  nc.text(w_var, "long_name", "relative vorticity dv/dx - du/dy");
  nc.text(w_var, "units", "s-1");
  nc.text(NC_GLOBAL, "Conventions", "CF-1.8");
  nc.text(NC_GLOBAL, "title", lattice.title);
  nc.text(NC_GLOBAL, "source", "auvtrack field --format netcdf");
  nc.text(NC_GLOBAL, "comment",
          "x east and y north in metres on the arena plane; time is the episode time (t = 0 at "
          "1970-01-01 00:00:00)");
  nc.end_definitions();

  nc.put(time_var, times);
  nc.put(y_var, axis);
  nc.put(x_var, axis);
  const std::size_t per_frame = axis.size() * axis.size();
  std::vector<double> u(per_frame), v(per_frame), w(per_frame);
  for (std::size_t f = 0; f < times.size(); ++f) {
    sample(f, u, v, w);
    nc.put_frame(u_var, f, axis.size(), u);
    nc.put_frame(v_var, f, axis.size(), v);
    nc.put_frame(w_var, f, axis.size(), w);
  }
  nc.close();
  file.commit();
}

}  // namespace auvtrack
