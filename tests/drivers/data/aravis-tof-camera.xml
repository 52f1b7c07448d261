<?xml version="1.0" encoding="utf-8"?>
<!-- A time-of-flight range camera for Aravis' fake camera (ArvFakeCamera / ArvGvFakeCamera): 16-bit Coord3D_C16
     range with the GenICam SFNC Scan3d nodes, 176x144 like the thesis' ToF camera. Register addresses are the ones
     the fake camera implements (arvfakecamera.h); Scan3d and the amplitude threshold live in spare register memory.
     Only the nodes the rangesift driver and Aravis' ArvCamera need are described. -->
<RegisterDescription ModelName="ToF" VendorName="rangesift" StandardNameSpace="None" SchemaMajorVersion="1"
    SchemaMinorVersion="0" SchemaSubMinorVersion="1" MajorVersion="1" MinorVersion="0" SubMinorVersion="0"
    ToolTip="Simulated time-of-flight camera" ProductGuid="0" VersionGuid="0"
    xmlns="http://www.genicam.org/GenApi/Version_1_0">

  <Category Name="Root" NameSpace="Standard">
    <pFeature>DeviceControl</pFeature>
    <pFeature>ImageFormatControl</pFeature>
    <pFeature>AcquisitionControl</pFeature>
    <pFeature>Scan3dControl</pFeature>
    <pFeature>TransportLayerControl</pFeature>
  </Category>

  <Category Name="DeviceControl" NameSpace="Standard">
    <pFeature>DeviceVendorName</pFeature>
    <pFeature>DeviceModelName</pFeature>
    <pFeature>DeviceID</pFeature>
  </Category>
  <StringReg Name="DeviceVendorName" NameSpace="Standard">
    <Address>0x48</Address><Length>32</Length><AccessMode>RO</AccessMode><pPort>Device</pPort>
  </StringReg>
  <StringReg Name="DeviceModelName" NameSpace="Standard">
    <Address>0x68</Address><Length>32</Length><AccessMode>RO</AccessMode><pPort>Device</pPort>
  </StringReg>
  <StringReg Name="DeviceID" NameSpace="Standard">
    <Address>0xd8</Address><Length>16</Length><AccessMode>RO</AccessMode><pPort>Device</pPort>
  </StringReg>

  <Category Name="ImageFormatControl" NameSpace="Standard">
    <pFeature>SensorWidth</pFeature>
    <pFeature>SensorHeight</pFeature>
    <pFeature>OffsetX</pFeature>
    <pFeature>OffsetY</pFeature>
    <pFeature>Width</pFeature>
    <pFeature>Height</pFeature>
    <pFeature>PixelFormat</pFeature>
  </Category>
  <IntReg Name="SensorWidth" NameSpace="Standard">
    <Address>0x11c</Address><Length>4</Length><AccessMode>RO</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <IntReg Name="SensorHeight" NameSpace="Standard">
    <Address>0x118</Address><Length>4</Length><AccessMode>RO</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <Integer Name="OffsetX" NameSpace="Standard">
    <pValue>OffsetXRegister</pValue><Min>0</Min><pMax>SensorWidth</pMax><Inc>1</Inc>
  </Integer>
  <IntReg Name="OffsetXRegister" NameSpace="Custom">
    <Address>0x130</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <Integer Name="OffsetY" NameSpace="Standard">
    <pValue>OffsetYRegister</pValue><Min>0</Min><pMax>SensorHeight</pMax><Inc>1</Inc>
  </Integer>
  <IntReg Name="OffsetYRegister" NameSpace="Custom">
    <Address>0x134</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <Integer Name="Width" NameSpace="Standard">
    <pValue>WidthRegister</pValue><Min>1</Min><pMax>SensorWidth</pMax><Inc>1</Inc>
  </Integer>
  <IntReg Name="WidthRegister" NameSpace="Custom">
    <Address>0x100</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <Integer Name="Height" NameSpace="Standard">
    <pValue>HeightRegister</pValue><Min>1</Min><pMax>SensorHeight</pMax><Inc>1</Inc>
  </Integer>
  <IntReg Name="HeightRegister" NameSpace="Custom">
    <Address>0x104</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <!-- PFNC values: Coord3D_C16 = 0x011000B8, Mono16 = 0x01100007 -->
  <Enumeration Name="PixelFormat" NameSpace="Standard">
    <EnumEntry Name="Coord3D_C16" NameSpace="Standard"><Value>17825976</Value></EnumEntry>
    <EnumEntry Name="Mono16" NameSpace="Standard"><Value>17825799</Value></EnumEntry>
    <pValue>PixelFormatRegister</pValue>
  </Enumeration>
  <IntReg Name="PixelFormatRegister" NameSpace="Custom">
    <Address>0x128</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>

  <Category Name="AcquisitionControl" NameSpace="Standard">
    <pFeature>AcquisitionMode</pFeature>
    <pFeature>AcquisitionStart</pFeature>
    <pFeature>AcquisitionStop</pFeature>
    <pFeature>AcquisitionFrameRate</pFeature>
    <pFeature>ExposureTime</pFeature>
    <pFeature>AmplitudeThreshold</pFeature>
  </Category>
  <Command Name="AcquisitionStart" NameSpace="Standard">
    <pValue>AcquisitionCommandRegister</pValue><CommandValue>1</CommandValue>
  </Command>
  <Command Name="AcquisitionStop" NameSpace="Standard">
    <pValue>AcquisitionCommandRegister</pValue><CommandValue>0</CommandValue>
  </Command>
  <IntReg Name="AcquisitionCommandRegister" NameSpace="Custom">
    <Address>0x124</Address><Length>4</Length><AccessMode>WO</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <Enumeration Name="AcquisitionMode" NameSpace="Standard">
    <EnumEntry Name="Continuous" NameSpace="Standard"><Value>1</Value></EnumEntry>
    <pValue>AcquisitionModeRegister</pValue>
  </Enumeration>
  <IntReg Name="AcquisitionModeRegister" NameSpace="Custom">
    <Address>0x12c</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <!-- The fake camera keeps a frame period in microseconds; the bounds on the period keep the converter's
       formula away from a division by zero when Aravis asks for the rate's range. -->
  <Float Name="AcquisitionFrameRate" NameSpace="Standard">
    <pValue>AcquisitionFrameRateConverter</pValue>
  </Float>
  <Converter Name="AcquisitionFrameRateConverter" NameSpace="Custom">
    <FormulaTo>(1000000 / FROM)</FormulaTo>
    <FormulaFrom>(1000000 / TO)</FormulaFrom>
    <pValue>AcquisitionFramePeriod</pValue>
  </Converter>
  <Integer Name="AcquisitionFramePeriod" NameSpace="Custom">
    <pValue>AcquisitionFramePeriodRegister</pValue><Min>1000</Min><Max>10000000</Max>
  </Integer>
  <IntReg Name="AcquisitionFramePeriodRegister" NameSpace="Custom">
    <Address>0x138</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <!-- Integration time of the ToF sensor, in microseconds (the fake camera's exposure register). -->
  <Float Name="ExposureTime" NameSpace="Standard">
    <pValue>ExposureTimeConverter</pValue><Min>10.0</Min><Max>100000.0</Max>
  </Float>
  <Converter Name="ExposureTimeConverter" NameSpace="Custom">
    <FormulaTo>FROM</FormulaTo>
    <FormulaFrom>TO</FormulaFrom>
    <pValue>ExposureTimeRegister</pValue>
  </Converter>
  <IntReg Name="ExposureTimeRegister" NameSpace="Custom">
    <Address>0x120</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
  <Integer Name="AmplitudeThreshold" NameSpace="Custom">
    <pValue>AmplitudeThresholdRegister</pValue><Min>0</Min><Max>65535</Max>
  </Integer>
  <IntReg Name="AmplitudeThresholdRegister" NameSpace="Custom">
    <Address>0x400</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- SFNC Scan3d: distance in mm = raw * Scale + Offset. -->
  <Category Name="Scan3dControl" NameSpace="Standard">
    <pFeature>Scan3dDistanceUnit</pFeature>
    <pFeature>Scan3dCoordinateScale</pFeature>
    <pFeature>Scan3dCoordinateOffset</pFeature>
  </Category>
  <Enumeration Name="Scan3dDistanceUnit" NameSpace="Standard">
    <EnumEntry Name="Millimeter" NameSpace="Standard"><Value>0</Value></EnumEntry>
    <Value>0</Value>
  </Enumeration>
  <Float Name="Scan3dCoordinateScale" NameSpace="Standard">
    <Value>0.25</Value>
  </Float>
  <Float Name="Scan3dCoordinateOffset" NameSpace="Standard">
    <Value>0.0</Value>
  </Float>

  <Category Name="TransportLayerControl" NameSpace="Standard">
    <pFeature>PayloadSize</pFeature>
  </Category>
  <IntSwissKnife Name="PayloadSize" NameSpace="Standard">
    <pVariable Name="WIDTH">Width</pVariable>
    <pVariable Name="HEIGHT">Height</pVariable>
    <Formula>WIDTH * HEIGHT * 2</Formula>
  </IntSwissKnife>
  <Integer Name="TLParamsLocked">
    <Visibility>Invisible</Visibility><Value>0</Value><Min>0</Min><Max>1</Max>
  </Integer>

  <Port Name="Device" NameSpace="Standard"/>
</RegisterDescription>
