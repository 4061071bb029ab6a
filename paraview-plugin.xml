<ServerManagerConfiguration>
  <!-- The fragmesh ParaView plugin: the mesher filter and the readers of formats VTK lacks.
       The defaults below must equal fm_options_default (Testing/VTK/test_plugin_xml.py checks it).
       Reader blocks between the BEGIN/END markers are dropped by Filter/CMakeLists.txt when the
       class is not part of the build. -->
  <ProxyGroup name="filters">
    <SourceProxy name="FragmentMesher" class="vtkFragmentMesher" label="Fragment Mesher">
      <Documentation
        short_help="Constrained tetrahedral mesh of a multi-region fragment model."
        long_help="Builds a tetrahedral mesh that conforms to every input face of a fragment model and labels each tet with its region.">
        The input is a polygonal surface model in the fragment-model encoding: cell arrays
        FragmentId (the surface patch of each face), RegionPositive (the region the right-hand-rule
        normal points to) and RegionNegative (the region behind it), -1 meaning the exterior.
        Without FragmentId each connected patch is a fragment; without the region arrays the regions
        are found by flood fill. Several inputs are appended and their coincident points merged.
        Optional seed points carry a point array RegionId and further arrays that are copied to every
        tet of the region the point lies in. The first output is the tet mesh with cell data
        RegionId, MinDihedralAngle, MaxDihedralAngle and the forced-tet causes (ForcedCause,
        ForcedCauseIds), point data InputVertexId (-1 for Steiner points), PointKind,
        ConstraintEdge and ConstraintFace, and the run statistics as field data; the second output holds the constrained triangles with FragmentId,
        RegionPositive, RegionNegative and InputFaceId, the faces a solver sets boundary conditions on.
      </Documentation>

      <InputProperty name="Input" command="AddInputConnection" clean_command="RemoveAllInputs"
                     port_index="0" multiple_input="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="cell" optional="1"/>
        <Documentation>
          One or more polygonal fragment models (vtkPolyData); they are appended.
        </Documentation>
      </InputProperty>

      <InputProperty name="SeedPoints" label="Seed Points" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPointSet"/>
        </DataTypeDomain>
        <Documentation>
          Optional region seed points with point data RegionId and per-region attributes
          (porosity, material name...), copied to every tet of the region containing the point.
          For a model without region arrays a seed's RegionId names the region it lies in.
        </Documentation>
        <Hints>
          <Optional/>
        </Hints>
      </InputProperty>

      <IntVectorProperty name="Lattice" command="SetLattice" number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="None"/>
          <Entry value="1" text="Cubic"/>
          <Entry value="2" text="Hexagonal"/>
          <Entry value="3" text="Adaptive"/>
        </EnumerationDomain>
        <Documentation>
          Auxiliary Steiner points inserted before the Delaunay step: none, a cubic lattice, a
          close-packed (hexagonal) lattice giving near-regular tets, or an octree-graded adaptive
          lattice, fine near the surfaces and coarser away from them. Points too close to an input
          face are rejected so that they create no slivers against it. The default, hexagonal
          at the median input edge length, gives a good mesh without tuning.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Spacing" command="SetSpacing" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Lattice spacing in model units; for the adaptive lattice the smallest spacing (a
          floor under the local input edge length). 0 uses Relative Spacing instead.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="RelativeSpacing" label="Relative Spacing"
                            command="SetRelativeSpacing" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>
          Lattice spacing (adaptive lattice: its floor) as a fraction of the diagonal of the
          model's bounding box; used when Spacing is 0. 0 means automatic: the cubic and
          hexagonal lattices take the median input edge length, the adaptive lattice follows
          the local input edge length near the surfaces with a floor of 0.002 of the diagonal.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="LatticeCoarse" label="Lattice Coarse Spacing"
                            command="SetLatticeCoarse" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Adaptive lattice only: the largest spacing, reached away from the surfaces (the lattice
          coarsens by at most 2:1 per octree level), in model units. 0 means 0.1 of the
          bounding-box diagonal.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="LatticeGuard" label="Lattice Guard"
                            command="SetLatticeGuard" number_of_elements="1"
                            default_values="0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>
          Lattice points closer to an input face than this fraction of the local spacing are not
          inserted, so that they make no slivers against the face. 0 means 0.5.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Improve" command="SetImprove" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Improve the mesh after it is built (smoothing, flips, peeling of boundary slivers and
          point insertion) without moving any vertex off its input edge or face.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="BadMinDihedral" label="Bad Min Dihedral"
                            command="SetBadMinDihedral" number_of_elements="1"
                            default_values="10">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>
          Degrees: a tet with a dihedral angle smaller than this is bad and a target of the
          improvement.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="BadMaxDihedral" label="Bad Max Dihedral"
                            command="SetBadMaxDihedral" number_of_elements="1"
                            default_values="165">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>
          Degrees: a tet with a dihedral angle larger than this is bad and a target of the
          improvement.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ImproveSeconds" label="Improve Seconds"
                            command="SetImproveSeconds" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Time budget of the improvement in seconds; 0 means no limit.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="ImprovePasses" label="Improve Passes"
                         command="SetImprovePasses" number_of_elements="1"
                         default_values="20">
        <IntRangeDomain name="range" min="0" max="100"/>
        <Documentation>
          The largest number of improvement passes over the bad tets.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="MemoryLimit" label="Memory Limit (MiB)" command="SetMemoryLimit"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0"/>
        <Documentation>
          The most memory the mesher may use, in MiB; 0 means no limit. The run stops with an
          error message when it would exceed the limit.
        </Documentation>
      </IntVectorProperty>

      <IdTypeVectorProperty name="RandomSeed" label="Random Seed" command="SetSeed"
                            number_of_elements="1" default_values="1" panel_visibility="advanced">
        <Documentation>
          Randomisation seed (0 or more) of the point insertion order; the mesh is the same for
          the same seed.
        </Documentation>
      </IdTypeVectorProperty>

      <IntVectorProperty name="Threads" label="Threads" command="SetThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="64"/>
        <Documentation>
          Worker threads of the mesher; 0 means one per core. The mesh is the same for every
          number of threads.
        </Documentation>
      </IntVectorProperty>

      <PropertyGroup label="Input">
        <Property name="Input"/>
        <Property name="SeedPoints"/>
      </PropertyGroup>
      <PropertyGroup label="Steiner points">
        <Property name="Lattice"/>
        <Property name="Spacing"/>
        <Property name="RelativeSpacing"/>
        <Property name="LatticeCoarse"/>
        <Property name="LatticeGuard"/>
      </PropertyGroup>
      <PropertyGroup label="Improvement">
        <Property name="Improve"/>
        <Property name="BadMinDihedral"/>
        <Property name="BadMaxDihedral"/>
        <Property name="ImproveSeconds"/>
        <Property name="ImprovePasses"/>
      </PropertyGroup>
      <PropertyGroup label="Output">
        <Property name="RandomSeed"/>
        <Property name="MemoryLimit"/>
        <Property name="Threads"/>
      </PropertyGroup>

      <OutputPort name="Tetrahedra" index="0"/>
      <OutputPort name="Constrained triangles" index="1"/>

      <Hints>
        <ShowInMenu category="Meshing"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <ProxyGroup name="sources">
    <!-- BEGIN vtkOFFFragmentReader -->
    <SourceProxy name="OFFFragmentReader" class="vtkOFFFragmentReader" label="OFF Fragment Reader">
      <Documentation short_help="Reads an OFF surface as a fragment model."
                     long_help="Reads an OFF surface; each connected component becomes a fragment.">
        Reads a Geomview OFF surface into the fragment-model encoding (FragmentId, RegionPositive,
        RegionNegative cell arrays) that the Fragment Mesher takes.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The OFF file to read.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="off" file_description="OFF surface (fragmesh)"/>
      </Hints>
    </SourceProxy>
    <!-- END vtkOFFFragmentReader -->

    <!-- BEGIN vtkTetGenPolyReader -->
    <SourceProxy name="TetGenPolyReader" class="vtkTetGenPolyReader" label="TetGen Poly Reader">
      <Documentation short_help="Reads a TetGen .poly or .smesh file as a fragment model."
                     long_help="Reads TetGen .poly/.smesh: facet markers become fragments, region attribute points become seed points.">
        Reads a TetGen piecewise linear complex. The first output is the fragment model (facet
        markers as FragmentId), the second the region attribute points as seed points with
        RegionId, ready for the Fragment Mesher's seed input.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The .poly or .smesh file to read.</Documentation>
      </StringVectorProperty>
      <OutputPort name="Fragment model" index="0"/>
      <OutputPort name="Seed points" index="1"/>
      <Hints>
        <ReaderFactory extensions="poly smesh" file_description="TetGen PLC (fragmesh)"/>
      </Hints>
    </SourceProxy>
    <!-- END vtkTetGenPolyReader -->

    <!-- BEGIN vtkGmshSurfaceReader -->
    <SourceProxy name="GmshSurfaceReader" class="vtkGmshSurfaceReader" label="Gmsh Surface Reader">
      <Documentation short_help="Reads the surface mesh of a Gmsh .msh file as a fragment model."
                     long_help="Reads Gmsh .msh 2.2 and 4.1 ASCII surface meshes: surface entities or physical tags become fragments.">
        Reads the triangles of a Gmsh .msh file (format 2.2 or 4.1, ASCII) into the fragment-model
        encoding, one fragment per surface entity or physical surface.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The .msh file to read.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="msh" file_description="Gmsh surface mesh (fragmesh)"/>
      </Hints>
    </SourceProxy>
    <!-- END vtkGmshSurfaceReader -->
  </ProxyGroup>
</ServerManagerConfiguration>
