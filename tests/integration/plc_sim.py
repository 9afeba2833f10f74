#!/usr/bin/python3
"""A stand-in PLC for the Modbus client-mode tests: a pymodbus TCP server
(Debian's python3-pymodbus) with 300 zeroed holding registers, addressed
from 0, unit 1.  Usage: plc_sim.py PORT"""
import logging, sys

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartTcpServer

logging.basicConfig(level=logging.ERROR)
block = ModbusSequentialDataBlock(0, [0] * 300)
store = ModbusSlaveContext(hr=block, zero_mode=True)
context = ModbusServerContext(slaves={1: store}, single=False)
StartTcpServer(context=context, address=("127.0.0.1", int(sys.argv[1])))
