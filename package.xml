<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pcl_astar</name>
  <version>0.1.0</version>
  <description>
    Approximate star-shaped (A*) decomposition of point clouds with outward normals, after
    J.-M. Lien, "Approximate Star-Shaped Decomposition of Point Set Data" (PBG 2007):
    epsilon-visibility with a box tree, as a PCL module with command-line tools.
  </description>
  <maintainer email="pcl_astar@example.org">pcl_astar developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>

  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>libqhull</depend>
  <!-- COIN-OR CBC for the exact guard cover; -DPCL_ASTAR_WITH_CBC=OFF builds without it -->
  <depend>coinor-libcbc-dev</depend>
  <!-- the tools' pictures -->
  <build_depend>libpng-dev</build_depend>
  <exec_depend>libpng-dev</exec_depend>

  <test_depend>gtest</test_depend>
  <doc_depend>doxygen</doc_depend>
  <!-- Google Benchmark (bench/) is optional: -DPCL_ASTAR_BUILD_BENCHMARKS=OFF without it -->

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
