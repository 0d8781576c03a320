rs_test(rs_output_signals_test SOURCES signals_test.cc LINK rs_output rs_allocation_counter)
rs_test(rs_output_run_file_test SOURCES run_file_test.cc LINK rs_output hdf5::hdf5 Threads::Threads)

# h5py interoperability (skipped loudly without RS_PYTHON).
rs_python_test(rs_output_h5py_interop_test SOURCES h5py_interop_test.cc LINK rs_output
               SCRIPT_VAR RS_H5PY_SCRIPT SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/h5py_check.py WHAT h5py)
